# REST behind a normal ClusterIP Service (kube-proxy balances HTTP/1.1 connections).
apiVersion: v1
kind: Service
metadata:
  name: veer
  labels:
    app.kubernetes.io/name: veer
spec:
  selector:
    app.kubernetes.io/name: veer
  ports:
    - name: http
      port: 8080
      targetPort: http
---
# gRPC multiplexes every call over one HTTP/2 connection, so a ClusterIP would pin a client
# to one pod. This headless Service publishes every ready pod's address in DNS for
# client-side balancing: dial `dns:///veer-grpc.<namespace>.svc:50051` with round_robin.
apiVersion: v1
kind: Service
metadata:
  name: veer-grpc
  labels:
    app.kubernetes.io/name: veer
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: veer
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
