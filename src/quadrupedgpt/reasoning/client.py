"""A chat client for any OpenAI-compatible endpoint (OpenAI, vLLM, Ollama, llama.cpp server), on the
``openai`` SDK.

Structured output follows the endpoint's capability (``ReasonerConfig.structured_output``):
``json_schema`` sends the answer's schema as ``response_format``; ``json_object`` asks for any JSON
object and writes the schema into the prompt; ``prompt`` sends no ``response_format`` at all; ``auto``
starts with ``json_schema`` and steps down when the endpoint rejects it (HTTP 400/422), remembering the
mode that works. HTTP 429/5xx and timeouts are retried by the SDK (``http_retries``, honouring
``Retry-After``); then a :class:`~quadrupedgpt.errors.ReasonerError` says what failed.

The API key comes from ``QUADRUPEDGPT_LLM_API_KEY``, else ``OPENAI_API_KEY``; it is never logged or
stored in the config. Local servers accept any key, so a placeholder is sent when neither is set.
"""

from __future__ import annotations

import json
import logging
import os
from typing import Any, Protocol

from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning.base import ReasonerConfig
from quadrupedgpt.reasoning.parsing import InvalidAnswer

log = logging.getLogger(__name__)
API_KEY_VARS = ("QUADRUPEDGPT_LLM_API_KEY", "OPENAI_API_KEY")
DEFAULT_BASE_URL = "https://api.openai.com/v1"
_MODES = ("json_schema", "json_object", "prompt")


class ChatClient(Protocol):
    """Sends one chat request and returns the answer text."""

    def complete(self, messages: list[dict[str, Any]], schema: dict[str, Any], schema_name: str,
                 temperature: float, seed: int | None = None) -> str:
        ...


def api_key_from_env() -> str | None:
    """The first API key variable that is set (the value is never logged)."""
    for var in API_KEY_VARS:
        value = os.environ.get(var, "").strip()
        if value:
            return value
    return None


class OpenAIChatClient:
    """:class:`ChatClient` over the ``openai`` SDK; the HTTP client is built on the first request."""

    def __init__(self, config: ReasonerConfig) -> None:
        self.config = config
        self.base_url = config.base_url or DEFAULT_BASE_URL
        self.mode = "json_schema" if config.structured_output == "auto" else config.structured_output
        self._client: Any = None

    def _sdk(self) -> Any:
        if self._client is None:
            import openai

            key = api_key_from_env()
            if key is None:
                log.info("no API key in %s; sending a placeholder (fine for local servers)",
                         " or ".join(API_KEY_VARS))
            self._client = openai.OpenAI(base_url=self.base_url, api_key=key or "not-set",
                                         timeout=self.config.timeout_s, max_retries=self.config.http_retries)
        return self._client

    def _request(self, mode: str, messages: list[dict[str, Any]], schema: dict[str, Any],
                 schema_name: str) -> dict[str, Any]:
        if mode == "json_schema":
            return {"messages": messages, "response_format": {
                "type": "json_schema", "json_schema": {"name": schema_name, "schema": schema, "strict": False}}}
        note = {"role": "system", "content": "Your answer must be one JSON object following this JSON "
                                             "schema:\n" + json.dumps(schema)}
        out: dict[str, Any] = {"messages": [messages[0], note, *messages[1:]]}
        if mode == "json_object":
            out["response_format"] = {"type": "json_object"}
        return out

    def complete(self, messages: list[dict[str, Any]], schema: dict[str, Any], schema_name: str,
                 temperature: float, seed: int | None = None) -> str:
        import openai

        sdk = self._sdk()
        while True:
            kwargs = self._request(self.mode, messages, schema, schema_name)
            if seed is not None:
                kwargs["seed"] = seed
            try:
                resp = sdk.chat.completions.create(model=self.config.model, temperature=temperature, **kwargs)
                break
            except (openai.BadRequestError, openai.UnprocessableEntityError) as exc:
                nxt = _MODES.index(self.mode) + 1
                if self.config.structured_output != "auto" or nxt >= len(_MODES):
                    raise ReasonerError(f"{self.base_url} rejected the request (HTTP {exc.status_code}): "
                                        f"{_short(exc)}") from None
                log.info("endpoint rejected response_format mode %s; trying %s", self.mode, _MODES[nxt])
                self.mode = _MODES[nxt]
            except openai.APITimeoutError:
                raise ReasonerError(f"{self.base_url} timed out after {self.config.timeout_s} s "
                                    f"({self.config.http_retries} retries)") from None
            except openai.RateLimitError:
                raise ReasonerError(f"{self.base_url} is rate limiting (HTTP 429) after "
                                    f"{self.config.http_retries} retries") from None
            except openai.APIStatusError as exc:
                raise ReasonerError(f"{self.base_url} answered HTTP {exc.status_code} after "
                                    f"{self.config.http_retries} retries: {_short(exc)}") from None
            except openai.APIConnectionError:
                raise ReasonerError(f"cannot reach {self.base_url}: is the server running?") from None
            except openai.OpenAIError as exc:
                raise ReasonerError(f"bad response from {self.base_url}: {_short(exc)}") from None
        choices = getattr(resp, "choices", None) or []
        content = choices[0].message.content if choices and choices[0].message else None
        if not isinstance(content, str) or not content.strip():
            raise InvalidAnswer("the answer was empty")
        return content


def _short(exc: Exception) -> str:
    return str(exc).replace("\n", " ")[:200]
