# A sweep as a Kubernetes Indexed Job: 8 pods, pod i runs shard i+1 of 8 into a shared volume.
#   kubectl create configmap ctf-sweep --from-file=sweep.toml=docs/sweep-example.toml
#   kubectl apply -f docs/sweep-k8s.yaml
#   # when the Job is complete, from any pod or machine that mounts the volume:
#   ctf sweep --merge /runs/my-sweep/shard-* --out /runs/my-sweep
# A pod that is restarted resumes its shard from its cells' checkpoints.
apiVersion: batch/v1
kind: Job
metadata:
  name: ctf-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: ctf
          image: registry.example.org/ctf-evo:latest   # an image with `ctf` on its PATH
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -e
              K=$((JOB_COMPLETION_INDEX + 1))
              DIR=/runs/my-sweep/shard-$K
              RESUME=""
              [ -f "$DIR/sweep.json" ] && RESUME=--resume
              exec ctf sweep /sweep/sweep.toml --shard "$K/8" --out "$DIR" --quiet $RESUME
          resources:
            requests: { cpu: "16", memory: 16Gi }
          volumeMounts:
            - { name: runs, mountPath: /runs }
            - { name: sweep, mountPath: /sweep }
      volumes:
        - name: runs
          persistentVolumeClaim: { claimName: ctf-runs }
        - name: sweep
          configMap: { name: ctf-sweep }
