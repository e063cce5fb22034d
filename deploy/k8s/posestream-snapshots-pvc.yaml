# The shared snapshot store: every replica reads and writes it (ReadWriteMany, e.g.
# NFS or CephFS; set storageClassName to such a class in your cluster).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: posestream-snapshots
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests: {storage: 10Gi}
