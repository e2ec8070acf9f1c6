"""The sweep's tracking server: open on loopback by default; anywhere else (and on loopback with
launcher.tracking_auth=true, as here) MLflow's basic-auth app with credentials generated per sweep."""

import base64
import json
import os
import urllib.error
import urllib.request
from platform.launch import CREDENTIALS_FILE, is_loopback, local_tracking_server

import pytest
from mlflow import MlflowClient


def test_only_loopback_addresses_count_as_loopback():
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("127.0.1.1")
    assert not is_loopback("10.1.2.3") and not is_loopback("192.168.0.7") and not is_loopback("no-such-host.invalid")


def post(uri: str, path: str, body: dict, credentials: dict | None = None) -> int:
    request = urllib.request.Request(
        f"{uri}/api/2.0/mlflow/{path}",
        data=json.dumps(body).encode(),
        method="POST",
        headers={"Content-Type": "application/json"},
    )
    if credentials:
        token = base64.b64encode(f"{credentials['username']}:{credentials['password']}".encode()).decode()
        request.add_header("Authorization", f"Basic {token}")
    try:
        with urllib.request.urlopen(request, timeout=60) as response:
            return response.status
    except urllib.error.HTTPError as error:
        return error.code


@pytest.mark.slow
@pytest.mark.e2e
def test_authenticated_server_refuses_anonymous_writes_and_keeps_its_password_private(tmp_path):
    server_dir = tmp_path / "_server"
    with local_tracking_server(f"sqlite:///{tmp_path}/mlflow.db", server_dir, auth=True) as uri:
        credentials_file = server_dir / CREDENTIALS_FILE
        assert credentials_file.stat().st_mode & 0o777 == 0o600
        credentials = json.loads(credentials_file.read_text())
        assert len(credentials["password"]) >= 32
        # The client in this process (and every process it starts) has them through the environment only.
        assert os.environ["MLFLOW_TRACKING_USERNAME"] == credentials["username"]
        assert os.environ["MLFLOW_TRACKING_PASSWORD"] == credentials["password"]
        client = MlflowClient(uri)
        experiment_id = client.create_experiment("secured")
        run_id = client.create_run(experiment_id).info.run_id
        client.log_metric(run_id, "eval/success", 0.5, step=0)

        assert post(uri, "runs/create", {"experiment_id": experiment_id}) == 401
        assert (
            post(
                uri,
                "runs/log-metric",
                {"run_id": run_id, "key": "eval/success", "value": 1.0, "timestamp": 0, "step": 1},
            )
            == 401
        )
        wrong = {**credentials, "password": "not-the-password"}
        assert (
            post(
                uri,
                "runs/log-metric",
                {"run_id": run_id, "key": "eval/success", "value": 1.0, "timestamp": 0, "step": 1},
                wrong,
            )
            == 401
        )
        assert (
            post(
                uri,
                "runs/log-metric",
                {"run_id": run_id, "key": "eval/success", "value": 1.0, "timestamp": 0, "step": 1},
                credentials,
            )
            == 200
        )
        assert sorted((m.step, m.value) for m in client.get_metric_history(run_id, "eval/success")) == [
            (0, 0.5),
            (1, 1.0),
        ]
    assert "MLFLOW_TRACKING_PASSWORD" not in os.environ  # restored after the server
    assert (server_dir / "basic_auth.db").stat().st_mode & 0o777 == 0o600  # the password's hash
    for path in server_dir.rglob("*"):
        if path.is_file() and path.name != CREDENTIALS_FILE and not path.suffix == ".db":
            assert credentials["password"] not in path.read_text(errors="replace"), path
