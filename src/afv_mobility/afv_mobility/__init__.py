"""AFV Ride mobility numerics without a running graph: ride-limiting speeds (NRMM 6 W absorbed
power, 2.5 g over obstacles), seat designs for them, campaigns on Dask and mobility maps.
"""
