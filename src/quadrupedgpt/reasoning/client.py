"""A chat client for any OpenAI-compatible endpoint (OpenAI, vLLM, Ollama, llama.cpp server), on the
``openai`` SDK.

Structured output follows the endpoint's capability (``ReasonerConfig.structured_output``):
``json_schema`` sends the answer's schema as ``response_format``; ``json_object`` sends it as
``response_format: {"type": "json_object", "schema": ...}``, which llama.cpp-style servers turn into a
grammar; if that is rejected too, ``json_object`` without the schema, the schema written into the
prompt instead; ``prompt`` sends no ``response_format``, only the schema in the prompt; ``auto``
starts with ``json_schema`` and steps down when the endpoint rejects the response format (HTTP 400 or
422, or a 500 whose message names ``response_format``/``json_schema``: llama-cpp-python's server),
remembering per endpoint (base URL) the mode that works, for every client in this process.

Every request sends ``max_tokens`` (the question's bound). The SDK's own retries are off: this client
retries HTTP 429/5xx, timeouts and refused connections ``http_retries`` times (honouring
``Retry-After``), all inside the question's wall-clock ``deadline`` (``time.monotonic()`` seconds),
each request's timeout cut to what is left of it. A 200 whose body is not a chat completion (an HTML
page: a wrong URL) is named as such, not read as an empty answer; an answer cut at ``max_tokens`` is an
:class:`~quadrupedgpt.reasoning.parsing.InvalidAnswer` (asked again).

The API key comes from ``QUADRUPEDGPT_LLM_API_KEY``, else ``OPENAI_API_KEY``; it is never logged or
stored in the config. Local servers accept any key, so a placeholder is sent when neither is set.
Errors name the endpoint without any ``user:password@`` part.
"""

from __future__ import annotations

import json
import logging
import os
import re
import time
from typing import Any, Protocol
from urllib.parse import urlsplit, urlunsplit

from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning.base import ReasonerConfig
from quadrupedgpt.reasoning.parsing import InvalidAnswer

log = logging.getLogger(__name__)
API_KEY_VARS = ("QUADRUPEDGPT_LLM_API_KEY", "OPENAI_API_KEY")
DEFAULT_BASE_URL = "https://api.openai.com/v1"
#: stepping order of ``auto``: json_object first carries the schema (llama.cpp servers make a grammar of
#: it), then, if that is rejected, goes bare
MODES = ("json_schema", "json_object", "json_object_bare", "prompt")
_FORMAT_WORDS = re.compile(r"response_format|json_schema|json schema|structured output", re.IGNORECASE)
#: the structured-output mode found to work, per endpoint (auto mode only)
_ENDPOINT_MODES: dict[str, str] = {}


class ChatClient(Protocol):
    """Sends one chat request and returns the answer text."""

    def complete(self, messages: list[dict[str, Any]], schema: dict[str, Any], schema_name: str,
                 temperature: float, seed: int | None = None, max_tokens: int | None = None,
                 deadline: float | None = None) -> str:
        ...


def api_key_from_env() -> str | None:
    """The first API key variable that is set (the value is never logged)."""
    for var in API_KEY_VARS:
        value = os.environ.get(var, "").strip()
        if value:
            return value
    return None


def redact_url(url: str) -> str:
    """``url`` without the ``user:password@`` part (for messages and traces)."""
    try:
        parts = urlsplit(url)
    except ValueError:
        return "<unparseable URL>"
    if parts.username is None and parts.password is None:
        return url
    host = parts.hostname or ""
    netloc = host + (f":{parts.port}" if parts.port else "")
    return urlunsplit((parts.scheme, "***@" + netloc, parts.path, parts.query, parts.fragment))


def forget_endpoint_modes() -> None:
    """Forget the structured-output modes learnt per endpoint (tests start each server fresh)."""
    _ENDPOINT_MODES.clear()


def names_response_format(status: int, message: str) -> bool:
    """Whether an HTTP error rejects the response format: 400/422 always, 500 when its message says so."""
    return status in (400, 422) or (status == 500 and bool(_FORMAT_WORDS.search(message)))


class OpenAIChatClient:
    """:class:`ChatClient` over the ``openai`` SDK; the HTTP client is built on the first request."""

    def __init__(self, config: ReasonerConfig) -> None:
        self.config = config
        self.base_url = config.base_url or DEFAULT_BASE_URL
        self.endpoint = redact_url(self.base_url)
        self._client: Any = None

    @property
    def mode(self) -> str:
        """The structured-output mode the next request uses."""
        if self.config.structured_output != "auto":
            return self.config.structured_output
        return _ENDPOINT_MODES.get(self.base_url, MODES[0])

    def _sdk(self) -> Any:
        if self._client is None:
            import openai

            key = api_key_from_env()
            if key is None:
                log.info("no API key in %s; sending a placeholder (fine for local servers)",
                         " or ".join(API_KEY_VARS))
            self._client = openai.OpenAI(base_url=self.base_url, api_key=key or "not-set",
                                         timeout=self.config.timeout_s, max_retries=0)
        return self._client

    def _request(self, mode: str, messages: list[dict[str, Any]], schema: dict[str, Any],
                 schema_name: str) -> dict[str, Any]:
        if mode == "json_schema":
            return {"messages": messages, "response_format": {
                "type": "json_schema", "json_schema": {"name": schema_name, "schema": schema, "strict": False}}}
        if mode == "json_object":      # the server constrains the answer to the schema: no need to spell it out
            return {"messages": messages, "response_format": {"type": "json_object", "schema": schema}}
        note = {"role": "system", "content": "Your answer must be one JSON object following this JSON "
                                             "schema:\n" + json.dumps(schema, separators=(",", ":"))}
        out: dict[str, Any] = {"messages": [messages[0], note, *messages[1:]]}
        if mode == "json_object_bare":
            out["response_format"] = {"type": "json_object"}
        return out

    # -- one request with retries inside the deadline --------------------------------------------
    def _post(self, kwargs: dict[str, Any], deadline: float) -> Any:
        import openai

        retries = 0
        while True:
            left = deadline - time.monotonic()
            over_budget = ReasonerError(f"{self.endpoint} gave no valid answer within the question's budget of "
                                        f"{self.config.budget_s:g} s (--llm-budget-s)")
            if left <= 0.05:
                raise over_budget
            sdk = self._sdk().with_options(timeout=min(self.config.timeout_s, left), max_retries=0)
            try:
                return sdk.chat.completions.with_raw_response.create(model=self.config.model, **kwargs)
            except openai.APIStatusError as exc:
                status, text = exc.status_code, _short(exc)
                if names_response_format(status, text) or status < 429 or status in (501, 505):
                    raise
                error = ReasonerError(f"{self.endpoint} answered HTTP {status} after {retries} retries: {text}")
                wait_s = _retry_after(getattr(exc, "response", None))
            except openai.APITimeoutError:
                if left < self.config.timeout_s:
                    raise over_budget from None
                error = ReasonerError(f"{self.endpoint} timed out after {min(self.config.timeout_s, left):.3g} s "
                                      f"({retries} retries)")
                wait_s = None
            except openai.APIConnectionError:
                error = ReasonerError(f"cannot reach {self.endpoint}: is the server running?")
                wait_s = None
            if retries >= self.config.http_retries:
                raise error
            wait_s = min(8.0, 0.5 * 2 ** retries) if wait_s is None else min(wait_s, 30.0)
            if time.monotonic() + wait_s >= deadline:
                raise error
            retries += 1
            log.info("%s; retry %d of %d in %.2f s", error, retries, self.config.http_retries, wait_s)
            time.sleep(wait_s)

    def complete(self, messages: list[dict[str, Any]], schema: dict[str, Any], schema_name: str,
                 temperature: float, seed: int | None = None, max_tokens: int | None = None,
                 deadline: float | None = None) -> str:
        import openai

        deadline = time.monotonic() + self.config.budget_s if deadline is None else deadline
        while True:
            mode = self.mode
            kwargs = self._request(mode, messages, schema, schema_name)
            kwargs["temperature"] = temperature
            if seed is not None:
                kwargs["seed"] = seed
            if max_tokens is not None:
                kwargs["max_tokens"] = int(max_tokens)
            try:
                raw = self._post(kwargs, deadline)
                break
            except openai.APIStatusError as exc:
                text = _short(exc)
                nxt = MODES.index(mode) + 1
                if (self.config.structured_output != "auto" or nxt >= len(MODES)
                        or not names_response_format(exc.status_code, text)):
                    raise ReasonerError(f"{self.endpoint} rejected the request (HTTP {exc.status_code}): "
                                        f"{text}") from None
                log.info("%s rejected response_format mode %s (HTTP %d); trying %s", self.endpoint, mode,
                         exc.status_code, MODES[nxt])
                _ENDPOINT_MODES[self.base_url] = MODES[nxt]
            except openai.OpenAIError as exc:
                raise ReasonerError(f"bad response from {self.endpoint}: {_short(exc)}") from None
        return self._content(raw)

    def _content(self, raw: Any) -> str:
        """The answer text of a raw HTTP 200 response; ReasonerError when it is not a chat completion."""
        kind = str(raw.headers.get("content-type", "?")).split(";")[0]
        try:
            body = json.loads(raw.text)
        except ValueError:
            body = None
        choices = body.get("choices") if isinstance(body, dict) else None
        if not isinstance(choices, list):
            raise ReasonerError(f"{self.endpoint} answered HTTP 200 but not with a chat completion ({kind}, "
                                f"{len(raw.text)} characters: {raw.text[:80]!r}); is the URL the API's "
                                "(it usually ends in /v1)?")
        first = choices[0] if choices and isinstance(choices[0], dict) else {}
        message = first.get("message") if isinstance(first.get("message"), dict) else {}
        content = message.get("content")
        if not isinstance(content, str) or not content.strip():
            raise InvalidAnswer("the answer was empty")
        if first.get("finish_reason") == "length":
            raise InvalidAnswer("the answer was cut off at the token limit (max_tokens); answer with a short "
                                "JSON object only", answer=content)
        return content

    def preflight(self, deadline: float | None = None) -> str:
        """A cheap check that the endpoint answers: the models list, or (where a server has none) a
        one-token completion. Returns what answered; ReasonerError when nothing does."""
        import openai

        deadline = time.monotonic() + min(self.config.budget_s, 30.0) if deadline is None else deadline
        left = max(0.1, deadline - time.monotonic())
        try:
            models = self._sdk().with_options(timeout=min(self.config.timeout_s, left), max_retries=0).models.list()
            names = [getattr(m, "id", "?") for m in getattr(models, "data", [])]
            return f"{self.endpoint}: {len(names)} model(s)" + (f" ({', '.join(names[:3])})" if names else "")
        except openai.APIConnectionError:
            raise ReasonerError(f"cannot reach {self.endpoint}: is the server running?") from None
        except openai.APITimeoutError:
            raise ReasonerError(f"{self.endpoint} did not answer the models list in {left:.3g} s") from None
        except (openai.AuthenticationError, openai.PermissionDeniedError) as exc:
            raise ReasonerError(f"{self.endpoint} refused the API key (HTTP {exc.status_code}): "
                                f"{_short(exc)}") from None
        except openai.OpenAIError as exc:
            log.info("%s has no usable models list (%s); asking for one token", self.endpoint, _short(exc))
        raw = self._post({"messages": [{"role": "user", "content": "Say OK."}], "max_tokens": 1}, deadline)
        self._content_any(raw)
        return f"{self.endpoint}: answered a one-token completion"

    def _content_any(self, raw: Any) -> None:
        try:
            self._content(raw)
        except InvalidAnswer:
            pass      # one token may be empty or cut off: the endpoint answered


def _retry_after(response: Any) -> float | None:
    headers = getattr(response, "headers", None) or {}
    for key, scale in (("retry-after-ms", 1e-3), ("retry-after", 1.0)):
        value = headers.get(key)
        if value is not None:
            try:
                return max(0.0, float(value) * scale)
            except ValueError:
                return None
    return None


def _short(exc: Exception) -> str:
    return str(exc).replace("\n", " ")[:200]
