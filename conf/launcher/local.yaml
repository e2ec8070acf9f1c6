# Runs on this machine: in-process one after another (workers: 1), or in worker processes. With more than
# one worker the sweep starts an MLflow tracking server on 127.0.0.1 over the SQLite file, because parallel
# writers to one SQLite file race.
name: local
workers: 1
