# veer: stateless planner replicas. Apply with `kubectl apply -f deploy/kubernetes/`.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: veer
  labels:
    app.kubernetes.io/name: veer
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: veer
  template:
    metadata:
      labels:
        app.kubernetes.io/name: veer
    spec:
      # preStop sleep (5 s) + drain (VEER_DRAIN_TIMEOUT_MS, 25 s) + closing connections (5 s).
      terminationGracePeriodSeconds: 40
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: veer
          image: veer:0.1.0
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
            - name: grpc
              containerPort: 50051
          env:
            - name: VEER_HTTP_ADDR
              value: "0.0.0.0:8080"
            - name: VEER_GRPC_ADDR
              value: "0.0.0.0:50051"
            - name: VEER_LOG_FORMAT
              value: json
            - name: VEER_DRAIN_TIMEOUT_MS
              value: "25000"
            - name: VEER_REQUEST_TIMEOUT_MS
              value: "20000"
          # Ready while taking work: /readyz turns 503 as soon as SIGTERM starts the drain.
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            failureThreshold: 1
          # Alive while the process answers the standard gRPC health service (the server
          # as a whole, service ""), which stays SERVING during the drain.
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            failureThreshold: 3
          lifecycle:
            # Let endpoints and load balancers drop this pod before the drain refuses work.
            preStop:
              sleep:
                seconds: 5
          resources:
            # The pool has one worker per available core, which the CPU limit sets; the
            # request equals it so that every worker has its core and the autoscaler's
            # utilisation is a share of what the pool can plan.
            requests:
              cpu: "2"
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
