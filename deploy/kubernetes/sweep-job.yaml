# A skelarm sweep as a Kubernetes Indexed Job: `completions` pods, each with its own
# completion index 0..completions-1 in the JOB_COMPLETION_INDEX variable (Kubernetes sets it
# in Indexed mode), run one shard each: the runs whose index ≡ JOB_COMPLETION_INDEX (mod N).
# Order and set-up: deploy/kubernetes/README.md. Before applying: the ConfigMap
# skelarm-scenario (scenario.toml + sweep.toml) and the PVC (results-pvc.yaml) exist.
apiVersion: batch/v1
kind: Job
metadata:
  name: skelarm-sweep
  labels:
    app.kubernetes.io/name: skelarm
    app.kubernetes.io/component: sweep
spec:
  completionMode: Indexed     # one pod per index, JOB_COMPLETION_INDEX set in each
  completions: 4              # N, the shard count: must equal SHARDS below
  parallelism: 2              # K, pods running at once
  backoffLimitPerIndex: 2     # retries of a failed shard, counted per index (Kubernetes >= 1.29)
  maxFailedIndexes: 0         # with it: give up on the Job once one index has failed for good
  ttlSecondsAfterFinished: 86400   # remove the finished Job and its pods after a day (not the PVC)
  template:
    metadata:
      labels:
        app.kubernetes.io/name: skelarm
        app.kubernetes.io/component: sweep
    spec:
      restartPolicy: Never    # a failed shard is retried in a new pod (backoffLimitPerIndex)
      containers:
        - name: sweep
          image: registry.example.org/skelarm:debian12   # built by deploy/kubernetes/README.md
          env:
            - name: SHARDS              # = spec.completions
              value: "4"
            - name: SWEEP_NAME          # the folder under /results for this sweep
              value: gains
            - name: CPUS                # parallel runs per pod: = the CPU request below
              value: "2"
          # skelarm sweep exits 1 when every run finished but some failed a threshold: a result
          # (in the shard's manifest, reported by the merge), so the pod succeeds. Any other
          # non-zero code (bad input, unwritable output, a bug, a signal) fails the pod.
          command: ["/bin/sh", "-c"]
          args:
            - |
              skelarm sweep /scenarios/scenario.toml --sweep /scenarios/sweep.toml \
                --shards "$SHARDS" --out "/results/$SWEEP_NAME/shards" \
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
        - name: scenario          # the scenario and its [sweep] file, from the ConfigMap
          configMap:
            name: skelarm-scenario
        - name: results           # shared by every pod and by the merge Job
          persistentVolumeClaim:
            claimName: skelarm-results
