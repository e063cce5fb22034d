# nginx in front of the fleet: the client's entry point (deploy/nginx/posestream.conf,
# mounted from the ConfigMap posestream-proxy).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: posestream-proxy
  labels: {app: posestream-proxy}
spec:
  replicas: 2
  selector:
    matchLabels: {app: posestream-proxy}
  template:
    metadata:
      labels: {app: posestream-proxy}
    spec:
      containers:
        - name: nginx
          image: nginx:1.22
          args: ["nginx", "-c", "/etc/posestream/nginx.conf", "-g", "daemon off;"]
          ports:
            - {name: grpc, containerPort: 50060}
          resources:
            requests: {cpu: 250m, memory: 64Mi}
            limits: {cpu: "1", memory: 256Mi}
          readinessProbe:
            tcpSocket: {port: 50060}
            periodSeconds: 5
          volumeMounts:
            - {name: config, mountPath: /etc/posestream, readOnly: true}
      volumes:
        - name: config
          configMap: {name: posestream-proxy}
---
apiVersion: v1
kind: Service
metadata:
  name: posestream-proxy
spec:
  type: LoadBalancer
  selector: {app: posestream-proxy}
  ports:
    - {name: grpc, port: 50060, targetPort: grpc}
