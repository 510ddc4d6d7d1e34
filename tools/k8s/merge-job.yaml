# Step 3, once every index of the map job succeeded: `focustune merge` checks the parts (all
# there, once each, of this plan, same backbone and settings) and writes /work/@MAP@.
apiVersion: batch/v1
kind: Job
metadata:
  name: focustune-merge-@NAME@
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: @IMAGE@
          command: ["/bin/sh", "-c", "exec focustune merge /work/plan.txt /work/part_*.map /work/@MAP@"]
          volumeMounts:
            - {name: work, mountPath: /work}
      volumes:
        - name: work
          persistentVolumeClaim: {claimName: @WORK_CLAIM@}
