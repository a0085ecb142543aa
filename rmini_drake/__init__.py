"""rmini_drake: the r_mini arm planning around moving obstacles, as a Drake systems diagram."""

__version__ = "0.1.0"
