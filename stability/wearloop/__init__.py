"""The wear-loop solver's stages, one idea per module (public entry: :func:`stability.roots.find_roots`).

* :mod:`.bound`: the proven bound on Re s;
* :mod:`.chain`: stage 1, the wear chain (Newton from first order);
* :mod:`.mechanical`: stage 2, the mechanical roots;
* :mod:`.proofs`: stage 3, each root's sign (the certificate layer's Rouche and Krawczyk);
* :mod:`.completeness`: stage 4, the list proven complete and the RHP counts;
* :mod:`.strips`, :mod:`.contour`, :mod:`.axis`: the counts (Rouche per strip; the argument
  principle on the certificate layer's counter; where the right-half contour runs);
* :mod:`.fallback`: rows solved again by the general solver.
"""
