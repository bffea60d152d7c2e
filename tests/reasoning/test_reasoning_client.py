"""The LMM client against the servers people run (loopback fakes of their behaviour): llama-cpp-python's
500 naming response_format, max_tokens, a 200 that is not a chat completion, one budget per question,
the cache keyed by endpoint and mode, raw answers and per-attempt errors in the trace, the cheap
preflight, and the offline fallback only when asked for."""

from __future__ import annotations

import json

import pytest

from quadrupedgpt.agent.trace import RecordingReasoner, Trace
from quadrupedgpt.errors import ConfigError, ReasonerError
from quadrupedgpt.reasoning import ReasonerConfig, make_reasoner
from quadrupedgpt.reasoning.client import redact_url
from quadrupedgpt.reasoning.lmm_reasoner import MAX_TOKENS, AnswerError

# llama-cpp-python 0.3.x answers a json_schema response_format with this 500 (pydantic's message)
LLAMA_500 = (b'{"error": {"message": "[{\'type\': \'literal_error\', \'loc\': (\'body\', \'response_format\', '
             b'\'type\'), \'msg\': \\"Input should be \'text\' or \'json_object\'\\"}]", "type": "internal_server_error"}}')
RANGES = {"body_height_m": "high", "step_freq_hz": "low", "body_pitch_rad": "neutral",
          "swing_height_m": "high", "stance_width_m": "medium", "gait": "trot", "reason": "stairs"}


def reasoner(server, **kw):
    cfg = {"backend": "openai", "base_url": server.url, "model": "test-model", "timeout_s": 5.0, "http_retries": 2}
    cfg.update(kw)
    return make_reasoner(ReasonerConfig(**cfg))


def test_500_naming_response_format_steps_down_once_and_is_remembered_per_endpoint(llm_server):
    llm_server.push(llm_server.Reply(status=500, raw=LLAMA_500), json.dumps({"terrain": "flat", "reason": "floor"}))
    assert reasoner(llm_server).match_sim_terrain("a kitchen floor").terrain == "flat"
    first, second = llm_server.requests           # no SDK retries of the 500: it named the format
    assert first["response_format"]["type"] == "json_schema"
    assert second["response_format"]["type"] == "json_object"
    assert second["response_format"]["schema"]["properties"]["terrain"]["enum"][0] == "flat"
    llm_server.push(json.dumps({"terrain": "upward_stairs", "reason": "steps"}))
    assert reasoner(llm_server).match_sim_terrain("steps").terrain == "upward_stairs"   # a new client
    assert llm_server.requests[2]["response_format"]["type"] == "json_object"           # remembered
    assert len(llm_server.requests) == 3


def test_a_plain_500_is_retried_and_not_taken_for_a_format_rejection(llm_server):
    boom = llm_server.Reply(status=500, raw=b'{"error": {"message": "out of memory"}}', headers={"retry-after-ms": "1"})
    llm_server.push(boom, json.dumps({"terrain": "flat"}))
    assert reasoner(llm_server).match_sim_terrain("floor").terrain == "flat"
    assert [r["response_format"]["type"] for r in llm_server.requests] == ["json_schema", "json_schema"]


def test_max_tokens_is_bounded_per_question(llm_server):
    llm_server.push(json.dumps({"terrain": "flat"}), json.dumps({"goal": {"category": "ball"}, "through": [],
                                                                 "avoid": [], "cautious": False}))
    r = reasoner(llm_server)
    r.match_sim_terrain("floor")
    r.parse_goal("find the ball")
    assert [q["max_tokens"] for q in llm_server.requests] == [MAX_TOKENS["match_sim_terrain"],
                                                              MAX_TOKENS["parse_goal"]]
    llm_server.push(json.dumps({"terrain": "flat"}))
    reasoner(llm_server, max_tokens=50).match_sim_terrain("floor")
    assert llm_server.requests[-1]["max_tokens"] == 50


def test_an_answer_cut_at_max_tokens_is_asked_again(llm_server):
    cut = json.dumps({"id": "x", "object": "chat.completion", "created": 0, "model": "m", "choices": [
        {"index": 0, "finish_reason": "length", "message": {"role": "assistant", "content": '{"terrain": "fl'}}]})
    llm_server.push(llm_server.Reply(raw=cut.encode()), json.dumps({"terrain": "flat"}))
    assert reasoner(llm_server).match_sim_terrain("floor").terrain == "flat"
    assert "token limit" in llm_server.requests[1]["messages"][-1]["content"]


def test_a_200_that_is_not_a_chat_completion_is_named_and_lss_ranges_fail(llm_server):
    html = llm_server.Reply(raw=b"<html><body>Welcome to nginx</body></html>", headers={"Content-Type": "text/html"})
    llm_server.default = html
    with pytest.raises(ReasonerError, match="not with a chat completion.*text/html"):
        reasoner(llm_server).match_sim_terrain("floor")
    with pytest.raises(ReasonerError, match="not with a chat completion"):
        reasoner(llm_server).locate_ranges("stairs going up")       # no silent fallback ranges
    assert len(llm_server.requests) == 2                            # not retried: a wrong URL stays wrong


def test_all_garbage_ranges_are_a_failed_question_not_full_ranges(llm_server):
    llm_server.default = llm_server.Reply(json.dumps({"foo": "bar"}))
    with pytest.raises(AnswerError, match="no sample gave a usable answer"):
        reasoner(llm_server, samples=2, max_attempts=2).locate_ranges("stairs")
    assert len(llm_server.requests) == 4                            # 2 samples x 2 attempts
    # a partly useful answer is kept (the one missing parameter falls back alone)
    llm_server.default = llm_server.Reply(json.dumps({k: v for k, v in RANGES.items() if k != "body_height_m"}))
    loc = reasoner(llm_server, samples=1, max_attempts=2).locate_ranges("stairs")
    assert list(loc.fallback) == ["body_height_m"] and loc.levels["swing_height_m"].value == "high"


def test_offline_fallback_only_when_asked(llm_server):
    llm_server.default = llm_server.Reply(json.dumps({"foo": "bar"}))
    r = reasoner(llm_server, samples=1, max_attempts=1, offline_fallback=True)
    loc = r.locate_ranges("stairs going up")
    assert loc.fallback == {} and any("offline reasoner answered" in w for w in loc.warnings)
    assert loc == make_reasoner().locate_ranges("stairs going up").model_copy(update={"warnings": loc.warnings})


def test_one_budget_covers_attempts_and_retries(llm_server):
    llm_server.default = llm_server.Reply(json.dumps({"terrain": "moon"}), delay_s=0.5)
    with pytest.raises(ReasonerError, match="budget of 2 s"):
        reasoner(llm_server, budget_s=2.0, max_attempts=20, timeout_s=5).match_sim_terrain("floor")
    assert 1 <= len(llm_server.requests) <= 4                     # cut by the budget, not after 20 attempts
    timeouts = llm_server.Reply(json.dumps({"terrain": "flat"}), delay_s=2.0)
    llm_server.default, llm_server.requests[:] = timeouts, []
    with pytest.raises(ReasonerError):
        reasoner(llm_server, budget_s=1.0, timeout_s=5, http_retries=5).match_sim_terrain("floor")
    assert len(llm_server.requests) == 1                          # one request, its timeout cut to the budget


def test_cache_key_holds_endpoint_and_mode(llm_server, tmp_path):
    other = type(llm_server)()                    # a second loopback server: another endpoint
    other.thread.start()
    try:
        llm_server.default = llm_server.Reply(json.dumps({"terrain": "flat"}))
        other.default = other.Reply(json.dumps({"terrain": "upward_stairs"}))
        cache = str(tmp_path)
        assert reasoner(llm_server, cache_dir=cache).match_sim_terrain("steps").terrain == "flat"
        assert reasoner(other, cache_dir=cache).match_sim_terrain("steps").terrain == "upward_stairs"
        assert reasoner(llm_server, cache_dir=cache).match_sim_terrain("steps").terrain == "flat"
        assert len(llm_server.requests) == 1 and len(other.requests) == 1      # each cached on its own
        reasoner(llm_server, cache_dir=cache, structured_output="prompt").match_sim_terrain("steps")
        assert len(llm_server.requests) == 2                                   # another mode: not a hit
    finally:
        other.httpd.shutdown()
        other.httpd.server_close()


def test_trace_keeps_raw_answers_and_attempt_errors(llm_server):
    llm_server.push("{not json", json.dumps({"terrain": "moon"}), json.dumps({"terrain": "flat", "reason": "ok"}))
    trace = Trace()
    rec = RecordingReasoner(reasoner(llm_server), trace)
    assert rec.match_sim_terrain("floor").terrain == "flat"
    [call] = trace.of_kind("reasoner_call")
    raws = [a.get("raw") for a in call["attempts"]]
    assert raws == ["{not json", '{"terrain": "moon"}', '{"terrain": "flat", "reason": "ok"}']
    assert "invalid JSON" in call["attempts"][0]["error"] and "moon" in call["attempts"][1]["error"]
    assert call["attempts"][2]["ok"] and all(a["seconds"] >= 0 for a in call["attempts"])


def test_preflight_is_the_models_list_or_one_token(llm_server):
    r = reasoner(llm_server)
    assert "1 model(s) (test-model)" in r.preflight()
    assert llm_server.gets == ["/v1/models"] and llm_server.requests == []
    llm_server.models = llm_server.Reply(status=404, raw=b'{"error": {"message": "no such path"}}')
    llm_server.push("OK")
    assert "one-token" in r.preflight()
    assert llm_server.requests[0]["max_tokens"] == 1


def test_errors_never_echo_url_credentials():
    assert redact_url("http://user:s3cret@127.0.0.1:9/v1") == "http://***@127.0.0.1:9/v1"
    r = make_reasoner(ReasonerConfig(backend="openai", base_url="http://user:s3cret@127.0.0.1:9/v1",
                                     http_retries=0, timeout_s=2))
    with pytest.raises(ReasonerError) as err:
        r.match_sim_terrain("floor")
    assert "s3cret" not in str(err.value) and "127.0.0.1:9" in str(err.value)
    with pytest.raises(ConfigError) as err:
        ReasonerConfig(backend="openai", base_url="ftp://user:s3cret@host/v1")
    assert "s3cret" not in str(err.value)


@pytest.mark.parametrize("field, value", [("timeout_s", float("nan")), ("budget_s", float("inf")),
                                          ("timeout_s", -1.0), ("max_attempts", 0), ("samples", True),
                                          ("max_tokens", 0)])
def test_config_refuses_non_finite_and_out_of_range_numbers(field, value):
    with pytest.raises(ConfigError, match=field):
        ReasonerConfig(backend="openai", **{field: value})


def _walk(node):
    if isinstance(node, dict):
        yield node
        for v in node.values():
            yield from _walk(v)
    elif isinstance(node, list):
        for v in node:
            yield from _walk(v)


def test_sent_schemas_keep_nullable_objects_whole_and_bound_lists(llm_server):
    """What llama.cpp's schema-to-grammar converter needs (measured with llama-cpp-python 0.3.38): a
    nullable field as ``anyOf [X, null]``, since a type list ``["object", "null"]`` became a grammar
    for *any* object (SmolLM2 then wrote ``"ordinal": "<number or null>"``) and ``["string", "null"]``
    lost its pattern; and ``maxItems`` on lists, so that the grammar closes a plan at its bound."""
    llm_server.push(json.dumps({"skills": [], "refusal": "nothing asked"}))
    reasoner(llm_server).decompose("hmm")
    schema = llm_server.requests[0]["response_format"]["json_schema"]["schema"]
    assert not [n for n in _walk(schema) if isinstance(n.get("type"), list)]
    nav = next(n for n in _walk(schema) if n.get("properties", {}).get("name", {}).get("const") == "navigate_to")
    goal = nav["properties"]["args"]["properties"]["goal"]["anyOf"]
    assert {"type": "null"} in goal
    fields = next(g for g in goal if g.get("type") == "object")["properties"]
    assert set(fields) == {"category", "color", "ordinal", "near", "attributes"}
    colour = next(c for c in fields["color"]["anyOf"] if c.get("type") == "string")
    assert "pattern" in colour                                   # names stay plain under the grammar
    assert schema["properties"]["skills"]["maxItems"] == 10


def test_a_long_invalid_answer_is_quoted_back_cut(llm_server):
    junk = json.dumps({"terrain": "flat", "reason": "x" * 5000})            # over the reason's limit
    llm_server.push(junk, json.dumps({"terrain": "flat"}))
    assert reasoner(llm_server).match_sim_terrain("floor").terrain == "flat"
    quoted = llm_server.requests[1]["messages"][-2]
    assert quoted["role"] == "assistant" and quoted["content"].endswith("[...cut]")
    assert len(quoted["content"]) < 700 and quoted["content"].startswith(junk[:600])
