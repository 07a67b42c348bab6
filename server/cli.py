"""The ``robolab`` command: ``robolab serve`` starts the REST API and the 3D lab together."""
from __future__ import annotations

import argparse
import os
import socket
import sys
import threading
import time
import urllib.request

import uvicorn

#: Seconds between two "still compiling" lines while one kernel group compiles (a cold cache compiles two groups of
#: ~15 s each on 2 cores, longer when they are busy: bench/bench_startup.py).
HEARTBEAT = 30.0
#: How long the banner waits for the REST API's /health (s): its workers import the app before they listen.
API_START_TIMEOUT = 300.0


class PortTakenError(RuntimeError):
    """A port ``robolab serve`` needs is in use (or not bindable): nothing has been started."""


def require_free_port(host: str, port: int, what: str, option: str) -> None:
    """Bind host:port once and release it, or raise PortTakenError naming the option that changes it."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as uvicorn does: TIME_WAIT is no conflict
        try:
            probe.bind((host, port))
        except OSError as exc:
            raise PortTakenError(f"the {what} port {port} on {host} is not free ({exc.strerror}): "
                                 f"stop what uses it, or choose another with {option} PORT") from exc


def _shown(host: str) -> str:
    """The address a browser on this machine uses for a server listening on host."""
    return {"0.0.0.0": "127.0.0.1", "::": "::1"}.get(host, host)


def _url(host: str, port: int, path: str = "") -> str:
    shown = _shown(host)
    return f"http://{f'[{shown}]' if ':' in shown else shown}:{port}{path}"


def _announce_when_listening(host: str, api_port: int, lab_port: int, key: str) -> None:
    """Print the banner once the REST API answers /health (so that every URL it prints works)."""
    deadline = time.monotonic() + API_START_TIMEOUT
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(_url(host, api_port, "/health"), timeout=2) as answer:
                if answer.status == 200:
                    break
        except OSError:
            time.sleep(0.2)
    else:
        print(f"Robot Modeling Lab: the REST API did not answer {_url(host, api_port, '/health')} "
              f"within {API_START_TIMEOUT:.0f} s", file=sys.stderr, flush=True)
        return
    print(f"Robot Modeling Lab\n  lab:      {_url(host, lab_port)}\n"
          f"  REST API: {_url(host, api_port)}  (docs: {_url(host, api_port, '/docs')})\n"
          f"  instructor's key (Present this tab, exercise results): {key}", flush=True)


def _compile_with_progress() -> float:
    """compile_kernels, printing a line per kernel group and one every HEARTBEAT seconds within a long group."""
    from server.models.warmup import compile_kernels

    done = threading.Event()
    start = time.monotonic()

    def heartbeat() -> None:
        while not done.wait(HEARTBEAT):
            print(f"  … still compiling, {time.monotonic() - start:.0f} s so far", flush=True)

    threading.Thread(target=heartbeat, daemon=True, name="robolab-heartbeat").start()
    try:
        return compile_kernels(progress=lambda line: print(f"  {line}", flush=True))
    finally:
        done.set()


def serve(host: str, api_port: int, lab_port: int, workers: int = 1) -> None:
    """Start the lab (viser, its own server thread) and the REST API (uvicorn: in this thread, or ``workers``
    processes sharing the store of saved robots, see ``server.storage``). The lab is one process.

    Both ports are checked first: a taken one raises PortTakenError before anything starts (viser would
    otherwise move to the next free port). The banner with the URLs is printed once the API answers.
    Ctrl-C or SIGTERM (``docker stop``) stops uvicorn, after which the lab is stopped too.
    """
    if api_port == lab_port:
        raise PortTakenError(f"the REST API and the lab need two ports, both are {api_port}: "
                             "change --api-port or --lab-port")
    require_free_port(host, lab_port, "lab", "--lab-port")
    require_free_port(host, api_port, "REST API", "--api-port")
    from web.app import create_lab  # the lab is optional for API-only use, so import it here
    from web.presenter import PRESENTER_KEY_ENV, presenter_key_from_env

    key = presenter_key_from_env()
    os.environ[PRESENTER_KEY_ENV] = key   # the API's processes check the same key (exercise results)

    print("Robot Modeling Lab: loading the compiled kernels (a fresh clone compiles them first: about 30 s on "
          "2 cores; then a fraction of a second)…", flush=True)
    seconds = _compile_with_progress()
    print(f"  ready in {seconds:.1f} s", flush=True)
    lab = create_lab(host=host, port=lab_port, presenter_key=key)
    if lab.get_port() != lab_port:  # taken between the check and now: viser moved on, say so and stop
        lab.stop()
        raise PortTakenError(f"the lab port {lab_port} on {host} was taken while the kernels compiled: "
                             "choose another with --lab-port PORT")
    threading.Thread(target=_announce_when_listening, args=(host, api_port, lab.get_port(), key), daemon=True,
                     name="robolab-banner").start()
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
        try:
            serve(args.host, args.api_port, args.lab_port, args.workers)
        except PortTakenError as exc:
            print(f"robolab serve: {exc}", file=sys.stderr, flush=True)
            sys.exit(1)


if __name__ == "__main__":
    main()
