# kubectl apply -k deploy/k8s  (after building and pushing the image; see
# docs/SCALING.md). The ConfigMaps are generated from the repository's files.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  # The snapshot store. For a shared directory instead (a ReadWriteMany volume):
  # list posestream-snapshots-pvc.yaml here in place of redis.yaml, and in
  # posestream-statefulset.yaml replace --snapshot_store with
  # --snapshot_dir=/snapshots and mount the claim there (the comments show how).
  - redis.yaml
  - posestream-service.yaml
  - posestream-statefulset.yaml
  - posestream-pdb.yaml
  - proxy.yaml
generatorOptions:
  disableNameSuffixHash: true
configMapGenerator:
  - name: posestream-proxy
    files:
      - nginx.conf=../nginx/posestream.conf
  # The motion models: put the trained *.model files in deploy/k8s/models/.
  - name: posestream-models
    files:
      - models/walking.model
