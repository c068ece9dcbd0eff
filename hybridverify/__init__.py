"""hybridverify: formal verification of hybrid systems and reachability for AUV docking.

Layers, bottom up (imports only point down): vehicles, control, automata, sim, reach,
certificates, check, report, cli.  See README.md and the thesis this package follows
("Docking control of an AUV into a moving ROV", 2010).
"""

__version__ = "0.1.0"
