# Step 2: one pod per cluster of the plan, an Indexed Job whose completion index is the cluster.
# Pod I maps cluster I into /work/part_I.map, keeping its training progress in /work/part_I.ckpt
# on the shared (ReadWriteMany) volume: a pod that is evicted or whose node fails is started
# again (backoffLimitPerIndex) and goes on from its checkpoint, writing the same part. Kubernetes
# sends SIGTERM and, after terminationGracePeriodSeconds, SIGKILL; focustune writes its
# checkpoint on the SIGTERM.
apiVersion: batch/v1
kind: Job
metadata:
  name: focustune-map-@NAME@
spec:
  completionMode: Indexed
  completions: @CLUSTERS@
  parallelism: @PARALLELISM@
  backoffLimitPerIndex: 3   # Kubernetes 1.29+; older clusters: drop it and raise backoffLimit
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      terminationGracePeriodSeconds: 120
      containers:
        - name: map
          image: @IMAGE@
          command: ["/bin/sh", "-c"]
          args:
            - |
              i=$JOB_COMPLETION_INDEX
              [ -f /work/part_$i.map ] && exit 0
              exec focustune map /data/@SCENE@ /work/part_$i.map --plan /work/plan.txt --cluster $i \
                --checkpoint /work/part_$i.ckpt --checkpoint-every 60 \
                --sfm /data/@SFM@ --weights /data/@WEIGHTS@
          resources:
            limits: {nvidia.com/gpu: 1}   # or the vendor's resource: amd.com/gpu, gpu.intel.com/i915
          volumeMounts:
            - {name: data, mountPath: /data, readOnly: true}
            - {name: work, mountPath: /work}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: @DATA_CLAIM@}
        - name: work
          persistentVolumeClaim: {claimName: @WORK_CLAIM@}
