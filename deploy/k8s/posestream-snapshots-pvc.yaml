# The shared snapshot store as a directory, the alternative to Redis (redis.yaml):
# every replica reads and writes it (ReadWriteMany, e.g. NFS or CephFS; set
# storageClassName to such a class in your cluster). Not in kustomization.yaml's
# resources by default; it says how to switch.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: posestream-snapshots
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests: {storage: 10Gi}
