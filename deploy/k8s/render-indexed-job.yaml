# Renders an animation as a Kubernetes Indexed Job: pod k of `completions`
# renders slice k of the frames (JOB_COMPLETION_INDEX, which Kubernetes sets
# in Indexed mode, with --shards equal to `completions`) into a shared
# ReadWriteMany volume. --resume lets a retried pod skip the frames already
# written. When the Job is complete, join the slices:
#
#   kubectl apply -f deploy/k8s/render-indexed-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/inbetween-render
#   inbetween stitch /mnt/frames/out --video film.mp4   # anywhere the volume is mounted
#
# The image needs the inbetween binary, libvulkan1 and a Vulkan driver
# (mesa-vulkan-drivers for lavapipe on CPUs, or the GPU vendor's), and
# ffmpeg only where `stitch` writes MP4 or WebM.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: inbetween-frames
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 50Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: inbetween-render
spec:
  completionMode: Indexed
  completions: 8 # the number of slices: keep --shards below equal to it
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: render
          image: registry.example.com/inbetween:latest
          command:
            - inbetween
            - render
            - /frames/scene.json
            - --out
            - /frames/out
            - --shards
            - "8"
            - --resume
            - --size
            - 1920x1080
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: frames
              mountPath: /frames
      volumes:
        - name: frames
          persistentVolumeClaim:
            claimName: inbetween-frames
