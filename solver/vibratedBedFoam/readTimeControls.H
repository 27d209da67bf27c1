const bool adjustTimeStep =
    runTime.controlDict().getOrDefault("adjustTimeStep", false);
const scalar maxCo =
    runTime.controlDict().getOrDefault<scalar>("maxCo", 1);
const scalar maxAcousticCo =
    runTime.controlDict().getOrDefault<scalar>("maxAcousticCo", GREAT);
const scalar maxDeltaT =
    runTime.controlDict().getOrDefault<scalar>("maxDeltaT", GREAT);
