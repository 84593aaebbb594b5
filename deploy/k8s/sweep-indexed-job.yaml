# A robustness sweep as a Kubernetes Indexed Job: pod I of N runs shard I/N,
#   rspm sweep /etc/rspm-sweep/sweeps/smoke.toml --out /out/shards/I --shard I/N --jobs 2
# with I from JOB_COMPLETION_INDEX (which the Job controller sets in every pod of an
# Indexed Job) and N = completions. The sweep file and every file it reads (its base
# scenarios) come from the ConfigMap rspm-sweep-spec, laid out as in the repository so
# that the sweep's relative paths hold; the outputs go to the volume rspm-sweep-out.
# When every index has completed, sweep-merge-job.yaml merges the shards into /out.
# deploy/k8s/README.md gives the steps; rspm/tests/it/deploy.rs runs these very commands.
#
# To change the number of shards, change `completions` and the N of `--shard` together
# (and the merge Job's list of shards); rspm/tests/it/deploy.rs checks that they agree.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rspm-sweep-out
spec:
  # Pods on several nodes write to it at once: a ReadWriteMany class (NFS, CephFS, ...).
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: rspm-sweep-shards
  labels:
    app.kubernetes.io/name: rspm-sweep
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # A failed pod is retried, up to 4 retries over all indices; a shard is deterministic,
  # so a retry only helps with a lost node, not with a bad sweep file.
  backoffLimit: 4
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rspm-sweep
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          # An image with the rspm binary on PATH (deploy/k8s/README.md).
          image: rspm:latest
          command:
            - rspm
            - sweep
            - /etc/rspm-sweep/sweeps/smoke.toml
            - --out
            - /out/shards/$(JOB_COMPLETION_INDEX)
            - --shard
            - $(JOB_COMPLETION_INDEX)/4
            - --jobs
            - "2"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: spec
              mountPath: /etc/rspm-sweep
              readOnly: true
            - name: out
              mountPath: /out
      volumes:
        - name: spec
          # One key per file, each placed at its path in the repository:
          #   kubectl create configmap rspm-sweep-spec --from-file=sweeps/smoke.toml \
          #     --from-file=scenarios/table4-upper.toml
          configMap:
            name: rspm-sweep-spec
            items:
              - key: smoke.toml
                path: sweeps/smoke.toml
              - key: table4-upper.toml
                path: scenarios/table4-upper.toml
        - name: out
          persistentVolumeClaim:
            claimName: rspm-sweep-out
