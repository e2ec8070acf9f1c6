# Runs as SLURM jobs through submitit: one job array per sweep, one job per run, requeued and resumed from
# the run's checkpoint when it is preempted or nears its time limit. Start the sweep on a login node, from
# the repository root, on a filesystem the nodes share (the repository, output_dir, the SQLite store): the
# jobs start in the repository root and log to an MLflow server the sweep starts at tracking_host.
name: slurm
workers: 32                     # runs at once: the job array's %-limit (array_parallelism follows it)
array_parallelism: ${.workers}  # sbatch --array=0-N%this: SLURM runs at most this many of the sweep's jobs at once
timeout_min: 720                # sbatch --time: a thesis-budget run takes 8-10 h on 2 cores; 90 s before the limit the job checkpoints and requeues itself (at most 3 times)
cpus_per_task: 2                # sbatch --cpus-per-task: a run uses `threads` (torch) plus MuJoCo's env.num_threads
mem_gb: 8                       # sbatch --mem: a run needs about 1 GB (networks, a 100000-item replay buffer, MuJoCo)
partition: null                 # sbatch --partition; null: the cluster's default partition
additional_parameters: {}       # any other sbatch option: +launcher.additional_parameters.account=myproject; chdir is the repository root
setup: []                       # shell lines before the run, e.g. ["module load python/3.11", "source .venv/bin/activate"]
tracking_host: 127.0.0.1        # the sweep's MLflow server listens here and jobs log to it: this machine's address as the nodes reach it (its hostname); 127.0.0.1 only for jobs on this machine
submitit_folder: ${output_dir}/${tracking.experiment}/_submitit  # sbatch scripts, job pickles, logs and results (on the shared filesystem)
