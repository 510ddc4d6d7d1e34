# Step 1 of mapping a scene on Kubernetes (tools/k8s/README section in the main README, "Kubernetes"):
# `focustune plan` writes /work/plan.txt on the shared volume. tools/k8s/run.sh fills in the
# @...@ fields and applies this, then map-indexed-job.yaml, then merge-job.yaml, waiting for each.
apiVersion: batch/v1
kind: Job
metadata:
  name: focustune-plan-@NAME@
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: plan
          image: @IMAGE@
          command: ["focustune", "plan", "/data/@SCENE@", "/work/plan.txt", "--clusters", "@CLUSTERS@",
                    "--sfm", "/data/@SFM@", "--weights", "/data/@WEIGHTS@"]
          args: [@SETTINGS@]
          volumeMounts:
            - {name: data, mountPath: /data, readOnly: true}
            - {name: work, mountPath: /work}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: @DATA_CLAIM@}
        - name: work
          persistentVolumeClaim: {claimName: @WORK_CLAIM@}
