"""How a recorded run ended, from the simulator's last ``sim/status`` in the bag (pure)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from auv_bag import BagError, open_bag
from auv_contract.interface import SIM_STATUS

STATUS_TOPIC = "/" + SIM_STATUS.name
"""The status topic as the project's recorder names it in a bag."""


@dataclass(frozen=True)
class RunStatus:
    """The simulator's last status of a run.

    Attributes:
        state: ``running``, ``finished`` or ``fault`` (the ``state`` value).
        message: The status message (a fault names its cause).
        t: Sim time of the status [s] (``nan`` if absent).
    """

    state: str
    message: str
    t: float

    @property
    def faulted(self) -> bool:
        """The simulator reported a fault: the record ends where the run broke."""
        return self.state == "fault"


def run_status(bag: str | Path, topic: str = STATUS_TOPIC) -> RunStatus | None:
    """The first fault status of ``topic`` in ``bag``, else its last status; ``None`` if the bag
    has no such topic.

    Raises:
        BagError: The bag cannot be read.
    """
    with open_bag(bag, allow_empty=True) as reader:
        if topic not in {t.name for t in reader.topics}:
            return None
        chosen = None
        for message in reader.messages(topic):
            try:
                status = reader.decode(message)
            except Exception as err:  # a malformed status is a bag problem, named as such
                raise BagError(f"{bag}: {topic}: cannot decode a status ({err})") from err
            values = {kv.key: kv.value for kv in status.values}
            chosen = (status, values)
            if values.get("state") == "fault":
                break  # the fault's own report; later ones only repeat "stopped (fault)"
        if chosen is None:
            return None
    status, values = chosen
    try:
        t = float(values.get("t", "nan"))
    except ValueError:
        t = float("nan")
    return RunStatus(values.get("state", ""), str(status.message), t)
