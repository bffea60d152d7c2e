"""A loopback OpenAI-compatible endpoint for the LMM backend tests (the one fake: the remote LMM).

``llm_server`` starts an ``http.server`` thread on 127.0.0.1 that answers ``POST /v1/chat/completions``
from a script of replies and records every request (headers and JSON body) for the test to check.
"""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest


def chat_body(content: str | None, model: str = "test-model") -> dict[str, Any]:
    return {"id": "chatcmpl-test", "object": "chat.completion", "created": 0, "model": model,
            "choices": [{"index": 0, "finish_reason": "stop",
                         "message": {"role": "assistant", "content": content}}],
            "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2}}


class Reply:
    """One scripted reply: a chat answer, an HTTP error, a raw body, or a delay before answering."""

    def __init__(self, content: str | None = None, status: int = 200, raw: bytes | None = None,
                 delay_s: float = 0.0, headers: dict[str, str] | None = None) -> None:
        self.content, self.status, self.raw, self.delay_s = content, status, raw, delay_s
        self.headers = headers or {}


class LoopbackLLM:
    Reply = Reply

    def __init__(self) -> None:
        self.requests: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        self.script: list[Reply] = []
        self.default: Reply | None = None
        self.models: Reply = Reply(raw=json.dumps({"object": "list", "data": [
            {"id": "test-model", "object": "model", "created": 0, "owned_by": "test"}]}).encode())
        self.gets: list[str] = []
        self.lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:  # keep test output quiet
                pass

            def do_GET(self) -> None:
                server.gets.append(self.path)
                reply = server.models if self.path == "/v1/models" else Reply(status=404, raw=b"{}")
                data = reply.raw if reply.raw is not None else b"{}"
                self.send_response(reply.status)
                self.send_header("Content-Type", reply.headers.get("Content-Type", "application/json"))
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def do_POST(self) -> None:
                body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
                with server.lock:
                    server.requests.append(json.loads(body))
                    server.headers.append({k.lower(): v for k, v in self.headers.items()})
                    reply = server.script.pop(0) if server.script else server.default
                if reply is None:
                    reply = Reply(status=500, raw=b'{"error": {"message": "script exhausted"}}')
                if reply.delay_s:
                    time.sleep(reply.delay_s)
                if self.path != "/v1/chat/completions":
                    reply = Reply(status=404, raw=b'{"error": {"message": "no such path"}}')
                data = reply.raw if reply.raw is not None else json.dumps(chat_body(reply.content)).encode()
                try:
                    self.send_response(reply.status)
                    self.send_header("Content-Type", reply.headers.get("Content-Type", "application/json"))
                    self.send_header("Content-Length", str(len(data)))
                    for k, v in reply.headers.items():
                        if k == "Content-Type":
                            continue
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):  # the client gave up (timeout test)
                    pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05},
                                       daemon=True)

    def push(self, *replies: Reply | str) -> None:
        self.script.extend(r if isinstance(r, Reply) else Reply(r) for r in replies)


@pytest.fixture
def llm_server(monkeypatch: pytest.MonkeyPatch):
    for var in ("HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy", "all_proxy"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("NO_PROXY", "127.0.0.1,localhost")
    monkeypatch.delenv("QUADRUPEDGPT_LLM_API_KEY", raising=False)
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    from quadrupedgpt.reasoning.client import forget_endpoint_modes

    forget_endpoint_modes()
    server = LoopbackLLM()
    server.thread.start()
    yield server
    server.httpd.shutdown()
    server.httpd.server_close()
