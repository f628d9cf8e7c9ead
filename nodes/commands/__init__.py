"""The commands of ``spacecraft-sim`` (:mod:`spacecraft_sim_nodes.cli` parses the command line and
calls them): :mod:`.run` (run, graph, node), :mod:`.bag` (bag check), :mod:`.reports` (the report
commands and their shared error and figure handling); :mod:`.startup` (the start-up signal guard),
:mod:`.args` (scenario loading, option types), :mod:`.bag_location` (where a bag goes)."""
