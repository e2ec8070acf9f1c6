# Chapter 3's encoders: one job trains one architecture on one data configuration for every latent size
# d_z in `d_z` and every repetition seed 0 .. repetitions-1, then reads out r_m and r_e (eqs. 3.14-3.15).
#   python -m platform encoders encoders_arch=C encoders_data.d_e=10 d_z=[1,4,8,16] repetitions=3
defaults:
  - encoders_data: synthetic
  - encoders_arch: A
  - encoders_training: thesis
  - _self_
  - override hydra/job_logging: stdout

d_z: [1, 2, 4, 8, 12, 16, 24, 32]
repetitions: 3      # section 3.3.5: each experiment is repeated 3 times
threads: 1          # torch intra-op threads
output_dir: runs
tracking:
  uri: null         # null: a SQLite file mlflow.db in the working directory
  experiment: encoders

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
