# One symflow batch as a Kubernetes Indexed Job: pod I runs static shard I of 4 (the index
# comes from JOB_COMPLETION_INDEX, the count from SYMFLOW_SHARDS = completions). All pods
# share one ReadWriteMany volume holding the meshes, the output folder and the store.
#
#   kubectl apply -f symflow-indexed-job.yaml
#   kubectl wait --for=condition=complete job/symflow-shards --timeout=24h
#   kubectl apply -f symflow-merge-job.yaml
#
# Rerun one failed shard (say 2): a copy of this Job with completions: 1, parallelism: 1 and
# JOB_COMPLETION_INDEX replaced by `--shard 2/4` in args (see docs/cluster.md).
apiVersion: batch/v1
kind: Job
metadata:
  name: symflow-shards
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: symflow
          image: ghcr.io/example/symflow:latest
          command: ["symflow"]
          args:
            - "--threads"
            - "2"
            - "run"
            - "default"
            - "/shared/meshes"
            - "--out"
            - "/shared/run"
            - "--cache"
            - "/shared/cache"
            - "--shard"
            - "auto"
          env:
            - name: SYMFLOW_SHARDS
              value: "4"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: symflow-shared
