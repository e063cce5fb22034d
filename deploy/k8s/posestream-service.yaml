# Headless: one DNS name per pod (posestream-N.posestream), for the proxy's ring.
apiVersion: v1
kind: Service
metadata:
  name: posestream
  labels: {app: posestream}
spec:
  clusterIP: None
  publishNotReadyAddresses: false
  selector: {app: posestream}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
    - {name: metrics, port: 9100, targetPort: metrics}
