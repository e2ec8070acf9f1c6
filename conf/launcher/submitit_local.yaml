# Runs as submitit jobs on this machine: the same job code as the slurm launcher (a run's resolved config;
# on submitit's USR2 signal a checkpoint and a restart that resumes the run), without a cluster, to try a
# sweep before sending it to SLURM. The sweep starts an MLflow server on 127.0.0.1 that the jobs log to.
name: submitit_local
workers: 2          # jobs at once; submitit starts every job it is given, so the next run is submitted when one ends
timeout_min: 1440   # a job is signalled (USR2) after this long, and restarts from its checkpoint (at most 3 times)
cpus_per_task: 2    # as in launcher=slurm, so that both take the same overrides; submitit does not limit it locally
mem_gb: 8           # as in launcher=slurm; not limited locally either
python: null        # the command that starts the jobs' python; null: this interpreter (e.g. "apptainer exec hrl-platform.sif python")
tracking_port: null # the tracking server's port; null: a free one
tracking_auth: false  # true: the server requires the sweep's credentials (generated per sweep) on 127.0.0.1 too
submitit_folder: ${output_dir}/${tracking.experiment}/_submitit  # job pickles, logs and results
