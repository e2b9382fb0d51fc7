"""pysph_f: a fast, verified SPH solver for explosives buried in soil.

The solver core is Fortran 2008 + OpenMP (``pysph_f._core``, wrapped by f2py);
this package builds and edits input decks, runs them in-process or through the
``sphf`` executable, opens their HDF5 results as numpy arrays and plots them.

>>> import pysph_f
>>> deck = pysph_f.Deck.load("cases/sod/deck_1d.nml")
>>> deck.set("region", "spacing", 0.005, index=0)
>>> res = pysph_f.run(deck, output="sod.h5")
>>> rho = res.frame(-1)["rho"]
"""
from .deck import Deck, DeckError, DeckReport, check_file, deck_help
from .results import Results, open_results
from .run import RestartError, RunError, RunInterrupted, restart, run, run_sphf, sphf_path
from .riemann import RiemannState, exact_riemann

__all__ = [
    "Deck", "DeckError", "DeckReport", "check_file", "deck_help", "Results", "open_results", "RunError", "run", "run_sphf",
    "sphf_path", "RiemannState", "exact_riemann", "RestartError", "RunInterrupted", "restart",
]
__version__ = "0.1.0"
