// Keep both Courant numbers under their limits; cut the step at once, grow
// it gently (as setDeltaT.H of OpenFOAM does for the flow Courant number).
if (adjustTimeStep)
{
    const scalar maxDeltaTFact = min
    (
        maxCo/(CoNum + SMALL),
        maxAcousticCo/(acousticCoNum + SMALL)
    );
    const scalar deltaTFact =
        min(min(maxDeltaTFact, 1.0 + 0.1*maxDeltaTFact), 1.2);

    runTime.setDeltaT(min(deltaTFact*runTime.deltaTValue(), maxDeltaT));

    Info<< "deltaT = " << runTime.deltaTValue() << endl;
}
