"""From design to rig: the design exported as a real-time controller in C99 or Python
(:mod:`~coop.export.controller` gathers and checks what it holds, :mod:`~coop.export.render`
writes the source, :mod:`~coop.export.build` compiles and loads it for software-in-the-loop runs
against the virtual lab). Beyond the thesis."""
