"""Road profiles along the ground (plain numpy/scipy, no rclpy)."""
from .base import ProfileError, RoadProfile
from .closed_form import CosineBumps, Sinusoid
from .factory import PROFILE_NAMES, PROFILE_OPTIONS, make_profile
from .iso8608 import Iso8608Road, band_rms, displacement_psd, road_class_by_letter
from .obstacles import HalfRound
from .tabulated import TabulatedProfile, load_csv_profile

__all__ = ['PROFILE_NAMES', 'PROFILE_OPTIONS', 'CosineBumps', 'HalfRound', 'Iso8608Road',
           'ProfileError', 'RoadProfile', 'Sinusoid', 'TabulatedProfile',
           'band_rms', 'displacement_psd', 'load_csv_profile', 'make_profile',
           'road_class_by_letter']
