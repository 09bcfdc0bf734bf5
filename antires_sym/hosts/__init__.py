"""Hosts other than an exact FE model, for Methods 2 and 3.

:mod:`~antires_sym.hosts.measured` takes measured receptances (FRFs) at the boundary and response DOF;
:mod:`~antires_sym.hosts.modal` takes the modes of a large FE model or of a modal test.
"""
