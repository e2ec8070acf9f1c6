"""`python -m platform.launch serve SERVER_DIR BACKEND_URI HOST PORT auth|open`: a detached sweep's tracking server
(started by `platform.launch.server.detached_tracking_server`)."""

import sys
from pathlib import Path
from platform.launch.server import serve

if sys.argv[1:2] != ["serve"] or len(sys.argv) != 7:
    sys.exit("usage: python -m platform.launch serve SERVER_DIR BACKEND_URI HOST PORT auth|open")
serve(Path(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6] == "auth")
