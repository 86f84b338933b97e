# A sharded sweep as a Kubernetes Indexed Job: `completions` pods, each running one part
# with `--shard auto/N`, its part from JOB_COMPLETION_INDEX (0-based, which the suite counts
# from), writing into its own folder of a shared volume. When the Job has completed, join the
# parts with `gantry-suite merge /results/part-* --out /results/merged` (a second Job, or by
# hand); the merged table is byte-identical to the unsplit sweep.
#
# Fill in the image (one with the installed gantry-suite binary and the sweep file) and the
# volume claim. Keep N in `completions`, `parallelism` and `--shard auto/N` equal.
apiVersion: batch/v1
kind: Job
metadata:
  name: gantry-sweep
spec:
  completionMode: Indexed
  completions: 3
  parallelism: 3
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: REGISTRY/gantry-suite:latest
          command: ["/bin/sh", "-c"]
          args:
            - exec gantry-suite sweep /sweeps/cogging.toml --shard auto/3 --jobs 2
              --out /results/part-${JOB_COMPLETION_INDEX}
          resources:
            requests: { cpu: "2", memory: 512Mi }
            limits: { cpu: "2", memory: 1Gi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: gantry-results }
