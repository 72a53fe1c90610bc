# A Kubernetes Indexed Job: pod k (JOB_COMPLETION_INDEX) renders frames k*CHUNK ..= k*CHUNK +
# CHUNK - 1 (the last chunk clamped to FRAMES - 1) into a ReadWriteMany volume that every pod
# mounts. completions = ceil(FRAMES / CHUNK): here 1000 frames in chunks of 20, 50 at a time.
# A pod that dies is restarted with the same index (backoffLimitPerIndex: Kubernetes 1.29 or
# later; drop it for backoffLimit on older clusters); --resume keeps the
# frames it wrote.
apiVersion: batch/v1
kind: Job
metadata:
  name: exploder-sh010
spec:
  completionMode: Indexed
  completions: 50
  parallelism: 50
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: exploder
          image: registry.example.com/exploder:latest
          env:
            - name: FRAMES
              value: "1000"
            - name: CHUNK
              value: "20"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -e
              first=$((JOB_COMPLETION_INDEX * CHUNK))
              last=$((first + CHUNK - 1))
              if [ "$last" -ge "$FRAMES" ]; then last=$((FRAMES - 1)); fi
              exec exploder render /shared/sh010/explosion.toml -o /shared/sh010/frames \
                --frames "$FRAMES" --size 1920x1080 \
                --start-frame "$first" --end-frame "$last" --resume
          resources:
            requests:
              cpu: "4"
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: exploder-shared
