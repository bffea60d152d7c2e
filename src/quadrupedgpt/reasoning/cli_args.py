"""Command-line flags that choose and configure a reasoner (shared by ``plan`` and ``bench``)."""

from __future__ import annotations

import argparse

from quadrupedgpt.reasoning.base import REASONERS, Reasoner, ReasonerConfig, make_reasoner


def add_reasoner_arguments(parser: argparse.ArgumentParser) -> None:
    """``--reasoner`` and the ``--llm-*`` flags. Any ``--llm-base-url``/``--llm-model`` selects the
    LMM backend unless ``--reasoner`` says otherwise."""
    g = parser.add_argument_group("reasoner")
    g.add_argument("--reasoner", choices=sorted(REASONERS), default=None,
                   help="backend (default: offline, or openai when an --llm-* endpoint flag is given)")
    g.add_argument("--llm-base-url", default=None, metavar="URL",
                   help="OpenAI-compatible endpoint, e.g. http://localhost:8000/v1 (vLLM), "
                        "http://localhost:11434/v1 (Ollama), http://localhost:8080/v1 (llama.cpp)")
    g.add_argument("--llm-model", default=None, metavar="NAME", help="model name at the endpoint")
    g.add_argument("--llm-timeout-s", type=float, default=None, metavar="S", help="one HTTP request's timeout "
                   "(default 60)")
    g.add_argument("--llm-budget-s", type=float, default=None, metavar="S",
                   help="wall clock for one question, every retry and attempt included (default 90)")
    g.add_argument("--llm-max-tokens", type=int, default=None, metavar="N",
                   help="answer length bound for every question (default: per question, 200-800)")
    g.add_argument("--llm-offline-fallback", action="store_true", default=None,
                   help="when the LMM gives no valid answer, let the offline reasoner answer (with a warning) "
                        "instead of stopping with an error")
    g.add_argument("--llm-structured-output", default=None,
                   choices=["auto", "json_schema", "json_object", "prompt"],
                   help="how to ask for JSON (default auto: json_schema, stepping down if rejected)")
    g.add_argument("--llm-cache-dir", default=None, metavar="DIR",
                   help="cache answers on disk (reruns are reproducible and free)")
    g.add_argument("--embeddings", default=None, choices=["auto", "minilm", "none"],
                   help="offline: unknown category words by MiniLM similarity (auto: when installed)")


def config_from_args(args: argparse.Namespace) -> ReasonerConfig:
    backend = args.reasoner or ("openai" if (args.llm_base_url or args.llm_model) else "offline")
    return ReasonerConfig(backend=backend).with_overrides(
        base_url=args.llm_base_url, model=args.llm_model, timeout_s=args.llm_timeout_s,
        budget_s=args.llm_budget_s, max_tokens=args.llm_max_tokens, offline_fallback=args.llm_offline_fallback,
        structured_output=args.llm_structured_output, cache_dir=args.llm_cache_dir,
        embeddings=args.embeddings)


def reasoner_from_args(args: argparse.Namespace) -> Reasoner:
    return make_reasoner(config_from_args(args))
