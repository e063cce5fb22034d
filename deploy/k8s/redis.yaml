# The fleet's snapshot store: one Redis that every replica writes its sessions'
# snapshots to (--snapshot_store=redis://posestream-redis:6379/0) and restores
# handed-over sessions from. The snapshots are hot state with an expiry (the
# session TTL) that the replicas rewrite every --snapshot_every_frames frames, so
# Redis keeps them in memory only: no RDB, no AOF, no volume. If Redis restarts,
# sessions go on; a hand-over in the seconds before their next snapshot would
# lose them (posestream_snapshot_store_errors_total counts the failed writes).
# Memory: about 1-3 MB per session (the session's request with its background
# JPEGs, and its particles); 3 replicas x 16 sessions need under 150 MB. When it
# is full, the keys nearest their expiry (the longest-idle sessions') go first.
#
# A managed Redis (ElastiCache, Memorystore, Azure Cache) works the same: leave
# this file out of kustomization.yaml and point --snapshot_store at it. Debian
# 12's hiredis 0.14 speaks neither TLS nor AUTH: use an endpoint reachable only
# from the cluster, or a TLS sidecar (stunnel) beside each replica.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: posestream-redis
  labels: {app: posestream-redis}
spec:
  serviceName: posestream-redis
  replicas: 1
  selector:
    matchLabels: {app: posestream-redis}
  template:
    metadata:
      labels: {app: posestream-redis}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 999
      containers:
        - name: redis
          image: redis:7.0
          args:
            - redis-server
            - --save
            - ""
            - --appendonly
            - "no"
            - --maxmemory
            - 768mb
            - --maxmemory-policy
            - volatile-ttl
          ports:
            - {name: redis, containerPort: 6379}
          resources:
            requests: {cpu: 500m, memory: 1Gi}
            limits: {cpu: "1", memory: 1Gi}
          readinessProbe:
            exec: {command: [redis-cli, ping]}
            periodSeconds: 5
          livenessProbe:
            exec: {command: [redis-cli, ping]}
            initialDelaySeconds: 5
            periodSeconds: 10
---
apiVersion: v1
kind: Service
metadata:
  name: posestream-redis
  labels: {app: posestream-redis}
spec:
  selector: {app: posestream-redis}
  ports:
    - {name: redis, port: 6379, targetPort: redis}
