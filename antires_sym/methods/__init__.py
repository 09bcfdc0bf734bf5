"""The paper's three methods, on top of the engines.

:mod:`~antires_sym.methods.modification` is Method 1 (scale a property of chosen elements by 1 + alpha,
Eqs. 7-18), :mod:`~antires_sym.methods.appendant` Method 2 (couple appendant structures through their
boundary impedance, Eqs. 19-35), :mod:`~antires_sym.methods.design` Method 3 (the beta that makes a DOF
antiresonant, Eqs. 36-40) and :mod:`~antires_sym.methods.damped` the damped designs of least amplitude.
"""
