"""Monte Carlo campaigns and parameter sweeps over a scenario (ROS-free).

:mod:`.spec` reads a campaign file and draws its samples reproducibly, :mod:`.quantities` names what
each sample measures and which runs it needs, :mod:`.engine` runs the samples on local processes or
a Dask cluster, :mod:`.results` appends the table as rows arrive (and resumes), :mod:`.summary` and
:mod:`.plots` make the statistics and figures.  :mod:`.plain` runs a sample in the plain loop; the
recorded graph's runner is ``spacecraft_sim_nodes.campaign_engine``.
"""

from .spec import CampaignError, CampaignSpec, load, loads

__all__ = ["CampaignError", "CampaignSpec", "load", "loads"]
