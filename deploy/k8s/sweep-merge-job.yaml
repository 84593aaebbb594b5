# The merge of the sharded sweep of sweep-indexed-job.yaml: once the Job rspm-sweep-shards
# is complete (`kubectl wait --for=condition=complete job/rspm-sweep-shards`), this writes
# into /out/merged what the unsharded sweep writes (rows.parquet, sweep.json, summary.json,
# report.md, figures/). Kubernetes has no dependency between Jobs, so it is applied after
# the wait (deploy/k8s/README.md). Every shard is named: a missing one is an error of rspm
# naming its indices. rspm/tests/it/deploy.rs runs this very command.
apiVersion: batch/v1
kind: Job
metadata:
  name: rspm-sweep-merge
  labels:
    app.kubernetes.io/name: rspm-sweep
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rspm-sweep
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: rspm:latest
          command:
            - rspm
            - sweep
            - merge
            - /out/shards/0
            - /out/shards/1
            - /out/shards/2
            - /out/shards/3
            - --out
            - /out/merged
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: rspm-sweep-out
