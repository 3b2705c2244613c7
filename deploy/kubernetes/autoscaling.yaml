# Planning is CPU-bound: scale on CPU. Keep at least one replica through voluntary
# disruptions (node drains, upgrades). The README's sizing table gives minReplicas and
# maxReplicas for a fleet: utilisation is against the pod's CPU request (2 cores), so 70 %
# is 1.4 cores of planning per replica, the rest headroom for the bursts of a fleet's
# once-a-second replans while new replicas start (veer is ready 10-60 ms after it starts;
# scheduling and pulling the image take longer).
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: veer
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: veer
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    # Up at once, doubling at most every 15 s; down only after 5 minutes below target, a
    # fifth at a time, so that a fleet's lull does not take away what its return needs.
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - type: Percent
          value: 100
          periodSeconds: 15
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Percent
          value: 20
          periodSeconds: 60
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: veer
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: veer
