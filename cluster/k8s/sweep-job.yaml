# A loopsim sweep as a Kubernetes Indexed Job: N pods (completions), P at a time (parallelism);
# the pod of completion index K runs
#
#   loopsim sweep $SWEEP --shard K/N --jobs $JOBS --out /results/shard-K
#
# (the sweep's runs i with i mod N = K) and writes /results/shard-K.parquet and .csv on a shared
# PersistentVolumeClaim. When the Job is complete, cluster/k8s/merge-job.yaml joins the N tables
# into /results/merged.parquet and .csv:
#
#   kubectl apply -f cluster/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/loopsim-sweep --timeout=24h
#   kubectl apply -f cluster/k8s/merge-job.yaml
#
# N appears twice and must agree: spec.completions and the SHARDS variable (a pod cannot read
# its Job's completions). The image is cluster/k8s/Dockerfile's, pushed where the cluster pulls
# from; SWEEP is a path inside it (its scenarios/ are in /opt/loopsim) or on the volume. Try the
# sweep with cluster/local-array.sh first. Needs Kubernetes ≥ 1.24 (Indexed Jobs are stable).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: loopsim-results
spec:
  # Pods on different nodes write to it at once: ReadWriteMany (NFS, CephFS, EFS, Filestore…).
  # On a one-node cluster ReadWriteOnce will do.
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: loopsim-sweep
spec:
  completionMode: Indexed
  completions: 8 # N, the shards; = SHARDS below
  parallelism: 4 # P, pods at a time
  # A failed pod is retried (a shard is deterministic: a retry only helps against a lost node).
  backoffLimit: 4
  template:
    metadata:
      labels:
        app.kubernetes.io/name: loopsim-sweep
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001 # the image's user
        fsGroup: 10001 # makes the volume writable by it
      containers:
        - name: shard
          image: loopsim:dev
          env:
            - name: SWEEP
              value: scenarios/sweeps/cart_lqr_region_map.toml
            - name: SHARDS
              value: "8" # = completions
            - name: JOBS
              value: "2" # threads per pod: = the CPU request below
            # Solved LMI designs shared by all pods (written then renamed: safe when shared).
            - name: LOOPSIM_CACHE_DIR
              value: /results/.lmi-cache
          # JOB_COMPLETION_INDEX is set by Kubernetes in every pod of an Indexed Job.
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec loopsim sweep "$SWEEP" --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --jobs "$JOBS" --out "/results/shard-$JOB_COMPLETION_INDEX"
          resources:
            requests:
              cpu: "2"
              memory: 256Mi # measured peak RSS, cart sweeps on 2 threads: 14 MB (analytic), 16 MB (both plants)
            limits:
              cpu: "2"
              memory: 1Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: loopsim-results
