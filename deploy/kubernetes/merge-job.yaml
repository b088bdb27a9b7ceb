# The merge of a skelarm sweep: reads /results/$SWEEP_NAME/shards (every shard-I-of-N.json and
# run folder the Indexed Job wrote) and writes index.html, summary.json, junit.xml and
# summary.md to /results/$SWEEP_NAME/merged. Apply it after the sweep Job is complete
# (deploy/kubernetes/README.md). It fails (exit 1) when a run is missing or duplicated; add
# --allow-missing to the args to merge a partial sweep.
apiVersion: batch/v1
kind: Job
metadata:
  name: skelarm-merge
  labels:
    app.kubernetes.io/name: skelarm
    app.kubernetes.io/component: merge
spec:
  completions: 1
  parallelism: 1
  backoffLimit: 0             # a missing run will not appear on a retry: fail at once
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: skelarm
        app.kubernetes.io/component: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/skelarm:debian12
          env:
            - name: SWEEP_NAME          # the same folder as in sweep-job.yaml
              value: gains
          command: ["skelarm"]
          # $(VAR) is expanded by Kubernetes from the container's env.
          args: ["merge", "/results/$(SWEEP_NAME)/shards", "--out", "/results/$(SWEEP_NAME)/merged"]
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: skelarm-results
