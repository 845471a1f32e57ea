r"""The RODAS4 tableau (Hairer & Wanner, *Solving ODEs II*, §IV.7), transformed form.

A 6-stage, order-4(3), L-stable, stiffly accurate Rosenbrock method:

.. math::

    (\tfrac{1}{h\gamma} I - J) K_i = f\Big(y_0 + \sum_{j<i} a_{ij} K_j\Big)
                                      + \sum_{j<i} \tfrac{c_{ij}}{h} K_j,
    \qquad y_1 = y_0 + \sum_j a_{6j} K_j + K_6,\quad \mathrm{err} = K_6 .

Stiff accuracy makes the last stage's argument the solution, so :math:`y_1` is the stage-6
input plus :math:`K_6` and :math:`K_6` itself is the embedded error estimate.

Only numbers live here; :mod:`hgchan.channel._rodas` applies them. Another Rosenbrock method
would be another module of this form.
"""

GAMMA = 0.25
A21 = 1.544
A31, A32 = 0.9466785280815826, 0.2557011698983284
A41, A42, A43 = 3.314825187068521, 2.896124015972201, 0.9986419139977817
A51, A52, A53, A54 = (1.221224509226641, 6.019134481288629, 12.53708332932087,
                      -0.6878860361058950)
C21 = -5.6688
C31, C32 = -2.430093356833875, -0.2063599157091915
C41, C42, C43 = -0.1073529058151375, -9.594562251023355, -20.47028614809616
C51, C52, C53, C54 = (7.496443313967647, -10.24680431464352, -33.99990352819905,
                      11.70890893206160)
C61, C62, C63, C64, C65 = (8.083246795921522, -7.981132988064893, -31.52159432874371,
                           16.31930543123136, -6.058818238834054)
