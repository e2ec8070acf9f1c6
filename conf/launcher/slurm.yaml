# Runs as SLURM jobs through submitit: one job array per sweep, one job per run, requeued and resumed from
# the run's checkpoint when it is preempted or nears its time limit. Start the sweep on a login node, from
# the repository root, on a filesystem the nodes share (the repository and its .venv at the same path on
# every node, output_dir, the SQLite store): the jobs start in the repository root and log to an MLflow
# server the sweep starts at tracking_host. On GPU nodes: gpus_per_node 1 and device=auto (README, "Scaling out").
name: slurm
workers: 32                     # runs at once: the job array's %-limit (array_parallelism follows it)
array_parallelism: ${.workers}  # sbatch --array=0-N%this: SLURM runs at most this many of the sweep's jobs at once
timeout_min: 720                # sbatch --time: a thesis-budget run takes 8-10 h on 2 cores; 90 s before the limit the job checkpoints and requeues itself (at most 3 times)
cpus_per_task: 2                # sbatch --cpus-per-task: a run uses `threads` (torch) plus MuJoCo's env.num_threads
mem_gb: 8                       # sbatch --mem: a run needs about 1 GB (networks, a 100000-item replay buffer, MuJoCo)
partition: null                 # sbatch --partition; null: the cluster's default partition (a CPU one: runs do not use GPUs)
account: null                   # sbatch --account: the allocation the jobs are charged to; null: your default account
qos: null                       # sbatch --qos; null: the account's default
gpus_per_node: null             # sbatch --gpus-per-node; null: CPU nodes; 1 with device=auto: the run takes its node's GPU
constraint: null                # sbatch --constraint: node features, e.g. "intel&avx512"
exclusive: false                # sbatch --exclusive: whole nodes per job (for timing runs)
additional_parameters: {}       # any other sbatch option, e.g. +launcher.additional_parameters.mail_user=me@example.org; chdir is the repository root
setup: []                       # shell lines before the run, e.g. ["module load python/3.11"]
python: null                    # the command that starts the jobs' python; null: this interpreter (.venv/bin/python), or e.g. "apptainer exec --bind /shared hrl-platform.sif python"
tracking_host: 127.0.0.1        # the sweep's MLflow server listens here and jobs log to it: this machine's address as the nodes reach it (its hostname); 127.0.0.1 only for jobs on this machine
tracking_port: null             # its port; null: a free one. Set one your cluster's firewall lets the nodes reach
tracking_auth: false            # true: the server requires the sweep's credentials even on 127.0.0.1; on any other address it always does
detach: false                   # true: submit, start the tracking server in a session of its own (it stops when the jobs have ended), print how to follow, return
submitit_folder: ${output_dir}/${tracking.experiment}/_submitit  # sbatch scripts, job pickles, logs and results (on the shared filesystem)
