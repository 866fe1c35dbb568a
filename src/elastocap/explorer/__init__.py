"""The interactive explorer: one self-contained HTML page over the equilibrium landscape."""
