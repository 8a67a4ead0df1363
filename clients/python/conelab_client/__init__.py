"""conelab_client — a Python client of the conelab rig server (conelab-rigd).

    from conelab_client import RigClient
    rig = RigClient("127.0.0.1:50051")
    campaign_id = rig.submit(preset="paper-classical", replicates=2, freqs=[0.5, 1, 2])
    for event in rig.watch(campaign_id):
        print(event["runs_done"], "/", event["runs_total"])
    points = rig.results(campaign_id)      # the "points" list of `conelab sweep --json`

Works with Debian's python3-grpcio and python3-protobuf. The generated stubs (package
`conelab.v1`) are laid next to this package by the build (build/python/).
"""

from .client import RigClient, RigError  # noqa: F401

__all__ = ["RigClient", "RigError"]
