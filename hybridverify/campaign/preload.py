"""Dask worker preload: import the simulation stack when a LocalCluster worker starts.

Named in :data:`hybridverify.campaign.executors.QUIET_WORKERS`; the local pool gets the same
from its forkserver preload.
"""

import hybridverify.campaign.worker  # noqa: F401
import hybridverify.check.run  # noqa: F401
