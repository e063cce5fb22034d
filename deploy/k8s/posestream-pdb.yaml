# Voluntary disruptions (node drains, upgrades) take one replica at a time; its
# sessions are handed over through the snapshot store.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: posestream
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app: posestream}
