"""The agent: an instruction in, skills executed on a robot with feedback, a trace out.

``Agent(reasoner, runner, trace).execute(instruction)``:

1. ``plan_instruction`` (decompose, then every navigate_to gets its goal, through and avoid);
   a refusal or a reasoner failure ends here, before anything moves.
2. The skills run in order through the :class:`~quadrupedgpt.skills.runner.SkillRunner`. Before each,
   a fallen robot is recovered (``stand_up``) and a skill that needs standing from another posture gets a
   ``stand_up`` first (role ``repair``); after a navigate_to that more skills follow, a ``stand_up``
   puts all four feet down in the skills' stance (role ``settle``: walking may end mid-step).
3. A failed skill: an unstable simulation (``ending`` ``unstable``) stops the run at once; after a
   fall the robot is recovered; a navigation that found no target after
   exploring, or found it unreachable, stops with that report (asking again cannot help); any other
   failure is re-planned at most ``max_replans`` times: the failed and remaining skills are told back
   to the reasoner as words and decomposed once more. Otherwise the run stops with the reason. A skill
   that is not available, or that raised an unexpected exception (a bug; logged with its traceback),
   stops the run at once.

The robot, simulated or real, is behind the runner; the reasoner is wrapped in a
:class:`~quadrupedgpt.agent.trace.RecordingReasoner` so that every call lands in the trace.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from quadrupedgpt.agent.report import AgentReport, StepOutcome, describe_call
from quadrupedgpt.agent.trace import RecordingReasoner, Trace
from quadrupedgpt.errors import QuadrupedGPTError, ReasonerError, SkillError
from quadrupedgpt.navigation.endings import FINAL_ENDINGS, Ending
from quadrupedgpt.reasoning.base import Reasoner
from quadrupedgpt.reasoning.planner import plan_instruction
from quadrupedgpt.skills.registry import SKILLS, Posture, SkillCall, validate_call
from quadrupedgpt.skills.runner import SkillResult, SkillRunner

log = logging.getLogger(__name__)

#: navigate_to endings that another attempt cannot change (the navigation layer's ``ending``)
FINAL_NAV_ENDINGS = frozenset(e.value for e in FINAL_ENDINGS)


@dataclass(frozen=True)
class AgentConfig:
    """Bounds on the agent's feedback loop."""

    max_replans: int = 1          # re-plans per instruction after a failed skill
    max_recoveries: int = 2       # stand_up recoveries per instruction after a fall
    preflight: bool = True        # ask the reasoner a cheap question before the first motion


def check_reasoner(reasoner: Reasoner) -> None:
    """The reasoner's own cheap check (an LMM endpoint: its models list or a one-token completion; the
    offline reasoner: nothing to check), or for a reasoner without one a test question (decompose "sit
    down"); ReasonerError with the cause if it fails."""
    check = getattr(reasoner, "preflight", None)
    try:
        if check is not None and check() is not None:
            return
        plan = reasoner.decompose("sit down")
    except QuadrupedGPTError as exc:
        raise ReasonerError(f"the reasoner ({getattr(reasoner, 'name', '?')}) did not answer a test question, "
                            f"so the robot was not moved: {exc}") from None
    if not plan.skills and plan.refusal is None:
        raise ReasonerError("the reasoner answered the test question with an empty plan; the robot was not moved")


def fell(result: SkillResult, posture: Posture | None) -> bool:
    """True when the skill reported a fall or the body is in no posture afterwards."""
    return posture is None or bool(result.data.get("fell")) or result.reason.startswith("fell")


def final_navigation_failure(result: SkillResult) -> bool:
    """A navigate_to that ended after exploring everything reachable or with the goal unreachable."""
    ending = str(result.data.get("ending", result.data.get("status", ""))).lower()
    return result.skill == "navigate_to" and ending in FINAL_NAV_ENDINGS


@dataclass
class _Run:
    """Mutable state of one instruction's execution."""

    report: AgentReport
    queue: list[SkillCall]
    replans: int = 0
    recoveries: int = 0
    repaired: set[int] = field(default_factory=set)


class Agent:
    """Executes instructions on ``runner`` with ``reasoner``; events go to ``trace``."""

    def __init__(self, reasoner: Reasoner, runner: SkillRunner, trace: Trace | None = None,
                 config: AgentConfig = AgentConfig()) -> None:
        self.trace = trace if trace is not None else Trace()
        self.reasoner = RecordingReasoner(reasoner, self.trace)
        self.runner, self.config = runner, config
        self._checked = not config.preflight
        self.current: AgentReport | None = None   # the instruction being carried out (or the last one)

    def preflight(self) -> None:
        """The cheap reasoner check, once per agent (also done by the first :meth:`execute`)."""
        if not self._checked:
            check_reasoner(self.reasoner)
            self._checked = True

    def execute(self, instruction: str) -> AgentReport:
        """Carry out one instruction; never raises for a robot or plan failure (see the report)."""
        self.preflight()
        self.trace.event("instruction", text=instruction)
        report = self.current = AgentReport(instruction)
        try:
            plan = plan_instruction(self.reasoner, instruction)
        except QuadrupedGPTError as exc:
            return self._end(report, "stopped", f"no plan: {exc}")
        self.trace.event("plan", skills=[c.to_dict() for c in plan.skills], refusal=plan.refusal,
                         warnings=plan.warnings)
        report.plan = list(plan.skills)
        report.warnings = list(plan.warnings)
        if plan.refusal or not plan.skills:
            return self._end(report, "refused", plan.refusal or "the plan has no skills")
        run = _Run(report, list(plan.skills))
        while run.queue:
            call = run.queue.pop(0)
            if not self._ready(run, call):
                return self._end(report, "stopped", report.reason)
            result = self._run_skill(report, call, "plan")
            if result.ok:
                if call.name == "navigate_to" and run.queue and not self._settle(run):
                    return self._end(report, "stopped", report.reason)
                continue
            if not self._after_failure(run, call, result):
                return self._end(report, "stopped", report.reason)
        return self._end(report, "done", "")

    # -- steps -----------------------------------------------------------------------------------
    def _run_skill(self, report: AgentReport, call: SkillCall, role: str) -> SkillResult:
        wall0 = time.time()
        try:
            result = self.runner.run(call.name, dict(call.args))
        except SkillError as exc:
            result = SkillResult(False, str(exc), float("nan"), float("nan"), {"error": "SkillError"},
                                 call.name, dict(call.args))
        except Exception as exc:  # a bug inside a skill: the plan ends with a record, not a traceback
            log.exception("skill %s crashed", call.name)
            result = SkillResult(False, f"crashed ({type(exc).__name__}: {exc}); this is a bug, see the log",
                                 float("nan"), float("nan"), {"error": "crash", "exception": repr(exc)},
                                 call.name, dict(call.args))
        wall1 = time.time()
        self.trace.event("skill", name=call.name, args=call.args, role=role, ok=result.ok, reason=result.reason,
                         start_s=result.start_s, end_s=result.end_s, wall_start=wall0, wall_end=wall1,
                         data=result.data)
        report.steps.append(StepOutcome(call, result, role, wall1 - wall0))
        return result

    def _recover(self, run: _Run, why: str) -> bool:
        if run.recoveries >= self.config.max_recoveries:
            run.report.reason = f"{why}; no recovery left ({self.config.max_recoveries} used)"
            return False
        run.recoveries += 1
        run.report.recoveries += 1
        self.trace.event("recovery", why=why, attempt=run.recoveries)
        result = self._run_skill(run.report, validate_call("stand_up"), "recovery")
        if not result.ok:
            run.report.reason = f"{why}; recovery (stand_up) failed: {result.reason}"
        return result.ok

    def _settle(self, run: _Run) -> bool:
        """After walking, all four feet down in the skills' stance (the walk may end mid-step)."""
        result = self._run_skill(run.report, validate_call("stand_up"), "settle")
        if not result.ok:
            run.report.reason = f"stand_up after walking failed: {result.reason}"
        return result.ok

    def _ready(self, run: _Run, call: SkillCall) -> bool:
        """Bring the robot into a posture ``call`` accepts (recovery after a fall, stand_up before a
        standing skill); False with ``report.reason`` set when that fails."""
        posture = self.runner.posture()
        spec = SKILLS[call.name]
        if posture is None and spec.requires != frozenset(Posture):
            return self._recover(run, f"the robot is down before {call.name}")
        if posture is not None and posture not in spec.requires and Posture.STANDING in spec.requires:
            result = self._run_skill(run.report, validate_call("stand_up"), "repair")
            if not result.ok:
                run.report.reason = f"{call.name} needs standing and stand_up failed: {result.reason}"
                return False
        return True

    def _after_failure(self, run: _Run, call: SkillCall, result: SkillResult) -> bool:
        """Handle a failed skill; True to go on with ``run.queue``."""
        why = f"{call.name} failed: {result.reason}"
        if result.data.get("ending") == Ending.UNSTABLE.value:     # a blown-up simulation: nothing to recover or re-plan
            run.report.reason = why
            return False
        if fell(result, self.runner.posture()) and not self._recover(run, why):
            return False
        if final_navigation_failure(result):
            run.report.reason = why
            return False
        if result.data.get("error") == "crash" or (result.data.get("error") == "SkillError"
                                                    and "not available" in result.reason):
            run.report.reason = why
            return False
        if run.replans >= self.config.max_replans:
            run.report.reason = f"{why} (after {run.replans} re-plan{'s' * (run.replans != 1)})"
            return False
        run.replans += 1
        run.report.replans += 1
        text = ", then ".join(describe_call(c) for c in [call, *run.queue])
        self.trace.event("replan", failed=call.name, reason=result.reason, text=text, attempt=run.replans)
        try:
            plan = plan_instruction(self.reasoner, text)
        except QuadrupedGPTError as exc:
            run.report.reason = f"{why}; re-planning failed: {exc}"
            return False
        self.trace.event("plan", skills=[c.to_dict() for c in plan.skills], refusal=plan.refusal,
                         warnings=plan.warnings, replan=run.replans)
        if plan.refusal or not plan.skills:
            run.report.reason = f"{why}; the re-plan is empty ({plan.refusal or 'no skills'})"
            return False
        run.queue = list(plan.skills)
        return True

    def interrupt(self) -> AgentReport | None:
        """After a KeyboardInterrupt inside :meth:`execute`: the unfinished instruction's report, ended
        as ``interrupted`` (and traced); None when no instruction was running."""
        report = self.current
        if report is None or report.status != "running":
            return None
        return self._end(report, "interrupted", "interrupted (Ctrl-C) before the plan was done")

    def _end(self, report: AgentReport, status: str, reason: str) -> AgentReport:
        report.status, report.reason = status, reason or report.reason
        self.trace.event("instruction_end", status=status, reason=report.reason, replans=report.replans,
                         recoveries=report.recoveries, skills=[s.as_dict() for s in report.steps])
        return report
