# Planning is CPU-bound: scale on CPU. Keep at least one replica through voluntary
# disruptions (node drains, upgrades).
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
