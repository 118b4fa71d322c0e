"""Every cost of a request bounded, on a real `stridelab serve` (uvicorn) subprocess: bodies over
their bound refused before they are read, a decompression bomb refused without decoding past
its bound (the server's resident memory measured), slow connections closed, and forwarded
headers believed from configured proxies only."""

from __future__ import annotations

import base64
import json
import os
import resource
import selectors
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import zstandard
from browser.lab import free_port, start_process, stop_processes, wait_healthy

from backend.core.config import Settings
from server.support import SHORT_TASK, bearer, lab_tokens, metrics
from sim_worker.simulation.recording import MAGIC

STRIDELAB = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "stridelab"
MIB = 1024 * 1024
RSS_GROWTH_BYTES = 8 * MIB  # what a refused request may add to the server's resident memory
SLOW_CONNECTIONS = 1000


@contextmanager
def serve(settings: Settings, log: Path, **env: str) -> Iterator[tuple[str, int]]:
    """`stridelab serve` on ``settings``' database with ``env`` added: (its URL, its pid)."""
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    environment = {
        **os.environ,
        "STRIDELAB_DATABASE_URL": settings.database_url,
        "STRIDELAB_VAR_DIR": str(settings.var_dir),
        "STRIDELAB_STATIC_DIR": str(settings.static_dir),
        **env,
    }
    args = [str(STRIDELAB), "serve", "--host", "127.0.0.1", "--port", str(port)]
    server = start_process(args, environment, log)
    try:
        wait_healthy(url, server, log)
        yield url, server.pid
    finally:
        stop_processes([server])


def rss_bytes(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


def raw_request(port: int, head: bytes, body_chunks: Iterator[bytes] | None = None) -> bytes:
    """Send ``head`` then ``body_chunks`` until the server answers (or closes); its answer."""
    with socket.create_connection(("127.0.0.1", port), timeout=30) as sock:
        sock.sendall(head)
        sock.setblocking(False)
        answer = b""
        for chunk in body_chunks or iter(()):
            try:
                answer += sock.recv(65536)
                break  # the server answered before the body was all sent
            except BlockingIOError:
                pass
            try:
                sock.sendall(chunk)
            except (BlockingIOError, ConnectionError):
                break
        sock.setblocking(True)
        while b"\r\n\r\n" not in answer:
            data = sock.recv(65536)
            if not data:
                break
            answer += data
        return answer


def chunked(size_bytes: int, chunk_bytes: int = MIB) -> Iterator[bytes]:
    """A chunked transfer encoding of ``size_bytes`` bytes of JSON-ish filler."""
    for _ in range(size_bytes // chunk_bytes):
        yield f"{chunk_bytes:x}\r\n".encode() + b"a" * chunk_bytes + b"\r\n"
    yield b"0\r\n\r\n"


def test_idle_connections_outlive_the_clients_keepalive_expiry() -> None:
    """The server closes an idle connection (keep-alive, and the header-read timer that also
    runs between requests) later than httpx, the CLI's and the workers' client, stops reusing
    one: equal ages let the server's close cross the client's next request (docs/server.md)."""
    # Two configured ages compared, no clock read: a busy machine cannot change the outcome.
    expiry = httpx.Limits().keepalive_expiry
    settings = Settings(migrate_on_start=False)
    assert expiry is not None
    assert settings.keep_alive_s > expiry and settings.header_read_s > expiry


def test_bodies_over_their_bound_are_refused_before_they_are_read(
    sqlite_database_url: str, tmp_path: Path
) -> None:
    settings = Settings(database_url=sqlite_database_url, var_dir=tmp_path / "var")
    with serve(settings, tmp_path / "server.log") as (url, pid):
        port = int(url.rsplit(":", 1)[1])
        login = "POST /api/auth/login HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        raw_request(port, (login + "Content-Length: 2\r\n\r\n{}").encode())  # warm up
        before = rss_bytes(pid)
        # Declared: refused from the header alone, nothing of the 200 MB is sent.
        declared = raw_request(port, (login + f"Content-Length: {200 * MIB}\r\n\r\n").encode())
        assert declared.startswith(b"HTTP/1.1 413"), declared
        # Chunked: refused once the first MiB is past, the rest never read.
        streamed = raw_request(
            port, (login + "Transfer-Encoding: chunked\r\n\r\n").encode(), chunked(200 * MIB)
        )
        assert streamed.startswith(b"HTTP/1.1 413"), streamed
        assert rss_bytes(pid) - before < RSS_GROWTH_BYTES, (before, rss_bytes(pid))
        # A result may carry the contract's recording: 2 MiB is no 413 there (401: no token).
        result = "/api/queue/trials/1/result"
        big = httpx.post(url + result, content=b"{" + b" " * 2 * MIB + b"}", timeout=30)
        assert big.status_code == 401, big.text
        refused = httpx.post(url + "/api/auth/login", content=b" " * 2 * MIB)
        assert refused.status_code == 413
        assert "larger than 1048576 bytes" in refused.json()["detail"]
        # A body that stalls: 408 once body_read_s passes (30 s by default: not waited here).
        assert httpx.get(url + "/api/health").status_code == 200


def bomb(decoded_bytes: int) -> bytes:
    """A recording whose header announces a one-frame walk and whose zstd frame decodes to
    ``decoded_bytes`` zeros (made chunk by chunk: the test holds none of it)."""
    header = {
        "format_version": 2,
        "rate_hz": 50.0,
        "joint_names": [],
        "kind": "simulated",
        "fall_time_s": None,
        "model_name": "stridelab-nao",
        "meta": {},
        "arrays": [
            {"name": "qpos_deltas", "shape": [1, 7]},
            {"name": "com_xy_mm", "shape": [1, 2]},
            {"name": "intended_path_xy_mm", "shape": [2, 2]},
        ],
    }
    header_bytes = json.dumps(header).encode()
    compressor = zstandard.ZstdCompressor(level=3).compressobj()
    zeros = bytes(MIB)
    frame = b"".join(compressor.compress(zeros) for _ in range(decoded_bytes // MIB))
    frame += compressor.flush()
    return MAGIC + len(header_bytes).to_bytes(4, "little") + header_bytes + frame


def test_a_decompression_bomb_is_refused_without_the_servers_memory_growing(
    settings: Settings, tmp_path: Path
) -> None:
    admin, worker = lab_tokens(settings.database_url, "admin-password")
    spec = {"name": "bomb", "algorithm": "pg", "parameters": [{"name": "X_tot"}], "n_iter": 1}
    recording = base64.b64encode(bomb(1024 * MIB)).decode()
    assert len(recording) < 64 * 1024  # 1 GiB of zeros in well under 64 KiB
    with (
        serve(settings, tmp_path / "server.log") as (url, pid),
        httpx.Client(base_url=url, timeout=60) as client,
    ):
        made = client.post(
            "/api/campaigns",
            params={"start": "true"},
            json={**spec, "task": SHORT_TASK},
            headers=bearer(admin),
        )
        assert made.status_code == 201, made.text
        worker_id = client.post(
            "/api/workers", json={"name": "w", "hostname": "h"}, headers=bearer(worker)
        ).json()["id"]
        claim = {"worker_id": worker_id, "limit": 1, "wait_s": 0}
        leased = client.post("/api/queue/claim", json=claim, headers=bearer(worker)).json()[0]
        path = f"/api/queue/trials/{leased['trial_id']}/result"

        def upload(lease_id: str, data: str) -> httpx.Response:
            body = {"lease_id": lease_id, "metrics": metrics(), "recording_b64": data}
            return client.post(path, json=body, headers=bearer(worker))

        warm = upload(leased["lease_id"], base64.b64encode(b"junk").decode())
        assert warm.status_code == 422, warm.text
        before = rss_bytes(pid)
        made_up = upload("0123456789abcdef-1", recording)
        assert made_up.status_code == 409, made_up.text  # the lease first: nothing decoded
        live = upload(leased["lease_id"], recording)
        assert live.status_code == 422, live.text
        assert live.json()["detail"][0]["loc"] == ["body", "recording_b64"]
        assert rss_bytes(pid) - before < RSS_GROWTH_BYTES, (before, rss_bytes(pid))
        # The lease is still live: a real result is taken.
        assert upload(leased["lease_id"], None).status_code == 200  # type: ignore[arg-type]


def test_slow_connections_are_closed_and_health_keeps_answering(
    sqlite_database_url: str, tmp_path: Path
) -> None:
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    wanted = SLOW_CONNECTIONS + 256
    if soft < wanted:
        resource.setrlimit(resource.RLIMIT_NOFILE, (min(wanted, hard), hard))
    settings = Settings(database_url=sqlite_database_url, var_dir=tmp_path / "var")
    log = tmp_path / "server.log"
    with serve(settings, log, STRIDELAB_HEADER_READ_S="3", STRIDELAB_BODY_READ_S="3") as (url, _):
        port = int(url.rsplit(":", 1)[1])
        slow: list[socket.socket] = []
        try:
            for _ in range(SLOW_CONNECTIONS):  # headers begun, never finished
                sock = socket.create_connection(("127.0.0.1", port), timeout=10)
                sock.sendall(b"GET /api/health HTTP/1.1\r\nHost: x\r\n")
                slow.append(sock)
            assert httpx.get(url + "/api/health", timeout=30).status_code == 200
            assert httpx.get(url + "/api/health/ready", timeout=30).status_code == 200
            assert closed_by_server(slow, 120) == SLOW_CONNECTIONS, log.read_text()[-2000:]
        finally:
            for sock in slow:
                sock.close()
        # A body that stalls is a 408 once body_read_s passes.
        stalled = raw_request(
            port, b"POST /api/auth/login HTTP/1.1\r\nHost: x\r\nContent-Length: 10\r\n\r\n{"
        )
        assert stalled.startswith(b"HTTP/1.1 408"), stalled
        assert httpx.get(url + "/api/health", timeout=30).status_code == 200


def closed_by_server(sockets: list[socket.socket], timeout_s: float) -> int:
    """How many of ``sockets`` the server closed (read to EOF) before ``timeout_s``."""
    selector = selectors.DefaultSelector()
    for sock in sockets:
        sock.setblocking(False)
        selector.register(sock, selectors.EVENT_READ)
    closed = 0
    deadline = time.monotonic() + timeout_s
    while closed < len(sockets) and time.monotonic() < deadline:
        for key, _ in selector.select(timeout=1):
            peer = key.fileobj
            assert isinstance(peer, socket.socket)
            try:
                data = peer.recv(65536)
            except ConnectionError:
                data = b""
            if not data:
                selector.unregister(peer)
                closed += 1
    selector.close()
    return closed


def failed_logins(url: str, count: int, forwarded: bool) -> list[int]:
    """``count`` failed log-ins, each a new name (the per-name limit never bites), each from
    a made-up address in X-Forwarded-For (if ``forwarded``); their statuses."""
    statuses = []
    for i in range(count):
        headers = {"X-Forwarded-For": f"10.1.{i // 250}.{i % 250 + 1}"} if forwarded else {}
        body = {"username": f"nobody-{i}", "password": "wrong-password"}
        statuses.append(httpx.post(f"{url}/api/auth/login", json=body, headers=headers).status_code)
    return statuses


def test_forwarded_headers_are_believed_from_configured_proxies_only(
    sqlite_database_url: str, tmp_path: Path
) -> None:
    settings = Settings(database_url=sqlite_database_url, var_dir=tmp_path / "var")
    limit = {"STRIDELAB_LOGIN_FAILURES_PER_CLIENT": "5"}
    with serve(settings, tmp_path / "direct.log", **limit) as (url, _):
        # No proxy configured: X-Forwarded-For from loopback changes nothing.
        assert failed_logins(url, 7, forwarded=True) == [401] * 5 + [429] * 2
    with serve(
        settings, tmp_path / "proxied.log", STRIDELAB_FORWARDED_ALLOW_IPS="127.0.0.1", **limit
    ) as (url, _):
        # Loopback declared a proxy: each forwarded address is its own client.
        assert failed_logins(url, 7, forwarded=True) == [401] * 7
        assert failed_logins(url, 6, forwarded=False) == [401] * 5 + [429]
