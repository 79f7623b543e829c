"""What a problem's report gives the optimisation's files."""

from __future__ import annotations

from typing import NamedTuple


class Report(NamedTuple):
    """A problem's report of its optimum (its figures already written)."""

    rows: list[dict]  #: the optimum table's rows: the optimum beside its references
    trajectory: object  #: the simulated optimal swimmer (``model.simulation.Trajectory``)
    application_id: str  #: of its Rerun recording (whose recording id is the fluid, or the
    #: objective where no fluid is named)
