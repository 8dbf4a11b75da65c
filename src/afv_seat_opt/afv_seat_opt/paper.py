"""The seed paper's published numbers for the 2-dof seat model and its optimisation.

Ramamurthy, Vinayagam & Roopchand, *Ergonomic Level Improving of Armoured Fighting Vehicle
Crew* (Def. Sci. J. 2018); section, equation and figure numbers are the paper's and
``ERRATA N`` is entry N of docs/ERRATA.md. Each number is written here once: the request
settings (:mod:`afv_seat_opt.settings`) take their paper defaults from these objects, and
the core compares with them. Symbols: ms occupant (sprung) mass, mt seat (unsprung) mass,
Ks, Cs the thigh/pelvis-to-seat (cushion) stiffness and damping, Kt the seat spring
(ERRATA 11). SI units (kg, N/m, N s/m). The test track (section 3.2: A' = 0.15 m, pitch
4 m, two waves, at 40 km/h) is the terrain's own (afv_terrain: its profile and run defaults).
"""
from afv_terrain.profiles.closed_form import PAPER_AMPLITUDE as PAPER_TRACK_AMPLITUDE
from afv_terrain.profiles.closed_form import PAPER_CYCLES as PAPER_TRACK_CYCLES
from afv_terrain.profiles.closed_form import PAPER_WAVELENGTH as PAPER_TRACK_WAVELENGTH
from afv_terrain.run import PAPER_SPEED_KMH as PAPER_TRACK_SPEED_KMH

__all__ = ['PAPER_BOUNDS', 'PAPER_GA_SETTINGS', 'PAPER_METHOD1_RESULT', 'PAPER_METHOD2_POINT',
           'PAPER_NOMINAL', 'PAPER_TRACK_AMPLITUDE', 'PAPER_TRACK_CYCLES',
           'PAPER_TRACK_SPEED_KMH', 'PAPER_TRACK_WAVELENGTH', 'PAPER_WEIGHTS']

#: Section 3.3.1: the nominal 2-dof values ms, mt (kg), Cs (N s/m), Ks, Kt (N/m).
PAPER_NOMINAL = {'ms': 61.0, 'mt': 10.0, 'Cs': 2475.0, 'Ks': 49340.0, 'Kt': 90000.0}
#: Eq 23: the bounds of the method-2 design variables, (low, high).
PAPER_BOUNDS = {'ms': (60.0, 62.0), 'mt': (8.0, 12.0), 'Cs': (1980.0, 2970.0),
                'Ks': (39472.0, 59208.0), 'Kt': (72000.0, 108000.0)}
#: Eq 18: the weights b1..b4 of F = sum b_i Y_i^2 (all 1 in the case study).
PAPER_WEIGHTS = (1.0, 1.0, 1.0, 1.0)
#: Section 3.3.2.1 (Matlab 2014a ga): population size, number of generations, function
#: tolerance, crossover fraction; 50 stall generations is Matlab's default StallGenLimit.
PAPER_GA_SETTINGS = {'population': 50, 'generations': 5000, 'tolerance': 1e-15,
                     'crossover_probability': 0.8, 'stall_generations': 50}
#: Section 4.4.1: the paper's method-1 numbers (Ks' N/m, Cs' N s/m).
PAPER_METHOD1_RESULT = {'Ks': 10891.0, 'Cs': 806.94}
#: Section 4.4.2: the paper's GA result (its F is 2.85e39, ERRATA 10).
PAPER_METHOD2_POINT = {'ms': 61.0, 'mt': 8.0, 'Cs': 1980.0, 'Ks': 39473.0, 'Kt': 72000.0}
