# The shared result volume: every sweep pod writes its runs into it and the merge Job reads
# them back, so it must be ReadWriteMany (NFS, CephFS, Azure Files, EFS, Filestore, …).
# Kept in a file of its own so that `kubectl delete -f sweep-job.yaml` never deletes results.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: skelarm-results
  labels:
    app.kubernetes.io/name: skelarm
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client   # a class of your cluster that provides ReadWriteMany
  resources:
    requests:
      storage: 20Gi                 # ~0.3 MB per run without pictures, ~3 MB with frames
