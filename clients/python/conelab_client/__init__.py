"""conelab_client — a Python client of the conelab rig server (conelab-rigd).

    from conelab_client import RigClient
    rig = RigClient("127.0.0.1:50051")
    campaign_id = rig.submit(preset="paper-classical", replicates=2, freqs=[0.5, 1, 2])
    for event in rig.watch(campaign_id):
        print(event["runs_done"], "/", event["runs_total"])
    points = rig.results(campaign_id)      # the "points" list of `conelab sweep --json`
    trace = rig.trace(campaign_id, 0, as_numpy=True)   # a numpy structured array
    trace["t_s"], trace["act_roll_deg"]

Without a server, from the rig's SQLite file (conelab_client.traces):

    from conelab_client import read_trace, decode_trace_chunk
    trace = read_trace("conelab.db", campaign_id, point_index=0, stream="platform")

A lab server (conelab-labd) has LabClient: rigs(), submit(...), get, list, cancel, wait,
results(id) (each point with its "rig_id").

Works with Debian's python3-grpcio and python3-protobuf (and python3-numpy for the numpy
traces). The generated stubs (package `conelab.v1`) are laid next to this package by the build
(build/python/).
"""

from .client import LabClient, RigClient, RigError  # noqa: F401
from .traces import decode_trace_chunk, read_trace  # noqa: F401

__all__ = ["LabClient", "RigClient", "RigError", "decode_trace_chunk", "read_trace"]
