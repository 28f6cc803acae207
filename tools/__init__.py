"""Code generators and offline tools that ship in the ``mrseat`` distribution as ``mrseat.tools``."""
