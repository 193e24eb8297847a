# The FMI 2.0 co-simulation FMU is added here (see the FMU issue); nothing is built yet.
