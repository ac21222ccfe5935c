# The gather step of symflow-indexed-job.yaml: apply it once that Job is complete
# (`kubectl wait --for=condition=complete job/symflow-shards`).
apiVersion: batch/v1
kind: Job
metadata:
  name: symflow-merge
spec:
  completions: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: ghcr.io/example/symflow:latest
          command: ["symflow"]
          args: ["merge", "/shared/run"]
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: symflow-shared
