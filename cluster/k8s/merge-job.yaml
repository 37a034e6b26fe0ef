# Joins the shard tables of cluster/k8s/sweep-job.yaml into the whole sweep's table,
# /results/merged.parquet and /results/merged.csv on the same PersistentVolumeClaim. Kubernetes
# Jobs have no dependencies of their own: apply this once the sweep Job is complete,
#
#   kubectl wait --for=condition=complete job/loopsim-sweep --timeout=24h
#   kubectl apply -f cluster/k8s/merge-job.yaml
#   kubectl logs job/loopsim-merge
#
# SHARDS must be the sweep Job's completions. The shards' tables are named one by one, 0 … N−1
# (not a glob), so that a missing shard is the merge's error, never a smaller table.
apiVersion: batch/v1
kind: Job
metadata:
  name: loopsim-merge
spec:
  backoffLimit: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: loopsim-merge
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: merge
          image: loopsim:dev
          env:
            - name: SHARDS
              value: "8" # = the sweep Job's completions
          command: ["/bin/sh", "-c"]
          args:
            - >-
              set -- ;
              k=0 ;
              while [ "$k" -lt "$SHARDS" ] ; do
              set -- "$@" "/results/shard-$k.parquet" ; k=$((k + 1)) ;
              done ;
              exec loopsim sweep merge /results/merged "$@"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 2Gi # the merge holds every shard's table at once
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: loopsim-results
