"""The ``robolab`` command: ``robolab serve`` starts the REST API and the 3D lab together."""
from __future__ import annotations

import argparse

import uvicorn


def serve(host: str, api_port: int, lab_port: int, workers: int = 1) -> None:
    """Start the lab (viser, its own server thread) and the REST API (uvicorn: in this thread, or ``workers``
    processes sharing the store of saved robots, see ``server.storage``). The lab is one process.

    Ctrl-C or SIGTERM (``docker stop``) stops uvicorn, after which the lab is stopped too.
    """
    from server.models.warmup import compile_kernels
    from web.app import create_lab  # the lab is optional for API-only use, so import it here

    print("Robot Modeling Lab: loading the compiled kernels (about 20 s the first time)…", flush=True)
    print(f"  ready in {compile_kernels():.1f} s", flush=True)
    lab = create_lab(host=host, port=lab_port)
    shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host
    print(f"Robot Modeling Lab\n  lab:      http://{shown}:{lab_port}\n"
          f"  REST API: http://{shown}:{api_port}  (docs: http://{shown}:{api_port}/docs)", flush=True)
    try:
        uvicorn.run("server.api.app:app", host=host, port=api_port, log_level="warning", workers=workers)
    finally:
        lab.stop()
        print("Robot Modeling Lab stopped.", flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="robolab", description="Robot Modeling Lab")
    commands = parser.add_subparsers(dest="command", required=True)
    serve_cmd = commands.add_parser("serve", help="start the REST API and the 3D lab")
    serve_cmd.add_argument("--host", default="127.0.0.1", help="interface to listen on (default 127.0.0.1)")
    serve_cmd.add_argument("--api-port", type=int, default=8000, help="REST API port (default 8000)")
    serve_cmd.add_argument("--lab-port", type=int, default=8080, help="lab port (default 8080)")
    serve_cmd.add_argument("--workers", type=int, default=1, choices=range(1, 33), metavar="N",
                           help="REST API processes (default 1); they share the saved robots")
    args = parser.parse_args(argv)
    if args.command == "serve":
        serve(args.host, args.api_port, args.lab_port, args.workers)


if __name__ == "__main__":
    main()
