"""Vehicle on a rough track: the bogie model, track irregularity and rides. docs/ride.md."""
from coilspring.vehicle.bogie import Bogie, VehicleParameters, load_vehicle_file
from coilspring.vehicle.ride import (RideResult, frequency_domain_psd, ride_profile, simulate_ride,
                                     welch_expectation)
from coilspring.vehicle.springs import beam_block, chain_block, flexible_block, linear_block
from coilspring.vehicle.track import (SPECTRUM_NAMES, Roughness, TrackProfile, TrackSpec, load_profile_csv,
                                      synthesize)

__all__ = ["Bogie", "VehicleParameters", "load_vehicle_file", "RideResult", "simulate_ride", "frequency_domain_psd",
           "welch_expectation", "ride_profile", "linear_block", "chain_block", "beam_block", "flexible_block", "SPECTRUM_NAMES",
           "Roughness", "TrackProfile", "TrackSpec", "load_profile_csv", "synthesize"]
