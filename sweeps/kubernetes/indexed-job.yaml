# A rollsweep sweep as a Kubernetes indexed Job: 4 completions, each one shard (its index
# comes from JOB_COMPLETION_INDEX), all writing into one shared volume. When the Job has
# succeeded, merge once (a second Job, or by hand):
#   kubectl apply -f sweeps/kubernetes/indexed-job.yaml
#   kubectl wait --for=condition=complete job/rollsweep-envelope
#   kubectl run rollsweep-merge --rm -i --image=IMAGE --overrides=... -- rollsweep merge /data/results/envelope_demo
# Replace IMAGE with an image that has the rollsweep binary and the sweeps/ directory, and
# the volume with a ReadWriteMany claim every pod can mount.
apiVersion: batch/v1
kind: Job
metadata:
  name: rollsweep-envelope
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2        # a failed shard is retried; it resumes its own chunks
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: IMAGE
          command: ["rollsweep", "sweep", "/sweeps/envelope_demo.toml",
                    "--out", "/data/results/envelope_demo", "--shards", "4", "--quiet"]
          resources:
            requests: {cpu: "2"}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: rollsweep-results}
