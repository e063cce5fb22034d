# The posestream-server fleet: 3 replicas with stable names (posestream-0..2) that
# nginx's consistent-hash ring lists through the headless Service. Each replica has
# 2 CPUs, the motion models from a ConfigMap, and the shared snapshot store for
# hand-over: Redis (redis.yaml), or a ReadWriteMany volume (see
# kustomization.yaml). Flags match docker/compose.yaml.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: posestream
  labels: {app: posestream}
spec:
  serviceName: posestream
  replicas: 3
  podManagementPolicy: Parallel
  selector:
    matchLabels: {app: posestream}
  template:
    metadata:
      labels: {app: posestream}
      # For a Prometheus that discovers pods (deploy/prometheus/prometheus-k8s.yml):
      # posestream-server's text exposition on the metrics port.
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9100"
        prometheus.io/path: /metrics
    spec:
      # Longer than --shutdown_grace: the drain writes every session's snapshot
      # after its streams have stopped.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: server
          image: posestream:latest
          imagePullPolicy: IfNotPresent
          # The image's entrypoint is posestream-server --model_dir /models
          # --address 0.0.0.0:50051 --metrics_port 9100.
          args:
            - --max_sessions=16
            - --shutdown_grace=10s
            - --snapshot_store=redis://posestream-redis:6379/0
            # With the ReadWriteMany claim instead: --snapshot_dir=/snapshots
            - --snapshot_shared
            - --snapshot_every_frames=60
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: metrics, containerPort: 9100}
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 1Gi}
          # Native gRPC probes on grpc.health.v1: a draining replica turns
          # NOT_SERVING and leaves the Service before it exits.
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 2
            failureThreshold: 1
          livenessProbe:
            grpc: {port: 50051}
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          volumeMounts:
            - {name: models, mountPath: /models, readOnly: true}
            # With the ReadWriteMany claim: - {name: snapshots, mountPath: /snapshots}
      volumes:
        - name: models
          configMap: {name: posestream-models}
        # With the ReadWriteMany claim:
        # - name: snapshots
        #   persistentVolumeClaim: {claimName: posestream-snapshots}
