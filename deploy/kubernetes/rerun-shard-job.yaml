# Rerun one shard of the sweep alone (the partition is deterministic: shard I of N is the runs
# whose index ≡ I mod N). A plain one-pod Job with the shard given by hand; set SHARD, apply,
# then delete and re-apply merge-job.yaml. The runs land whole and replace the old ones, and
# shard-I-of-N.json is written again.
apiVersion: batch/v1
kind: Job
metadata:
  name: skelarm-rerun-shard
  labels:
    app.kubernetes.io/name: skelarm
    app.kubernetes.io/component: sweep
spec:
  completions: 1
  parallelism: 1
  backoffLimit: 2
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: skelarm
        app.kubernetes.io/component: sweep
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: registry.example.org/skelarm:debian12
          env:
            - name: SHARD               # I/N: N must be the sweep Job's completions
              value: "2/4"
            - name: SWEEP_NAME
              value: gains
            - name: CPUS
              value: "2"
          # As in sweep-job.yaml: exit 1 (thresholds failed) is a result, not a pod failure.
          command: ["/bin/sh", "-c"]
          args:
            - |
              skelarm sweep /scenarios/scenario.toml --sweep /scenarios/sweep.toml \
                --shard "$SHARD" --out "/results/$SWEEP_NAME/shards" \
                --jobs "$CPUS" --no-render --quiet
              rc=$?
              [ "$rc" -le 1 ] || { echo "skelarm sweep: exit code $rc" >&2; exit "$rc"; }
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: scenario
              mountPath: /scenarios
              readOnly: true
            - name: results
              mountPath: /results
      volumes:
        - name: scenario
          configMap:
            name: skelarm-scenario
        - name: results
          persistentVolumeClaim:
            claimName: skelarm-results
