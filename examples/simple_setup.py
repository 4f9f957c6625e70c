"""Plan the paper's case 2 with JumpAStar in a plain og.SimpleSetup, simplify the path,
and time-parameterise it for the TurtleBot2."""

from ompl import geometric as og

from gridplan_ompl import JumpAStar, load_robot, make_setup, time_parameterize


# --8<-- [start:main]
def main() -> None:
    ss = make_setup(scenario="case2")  # the lab, the TurtleBot2 cylinder, FCL validity
    si = ss.getSpaceInformation()
    planner = JumpAStar(si, resolution=0.05)
    ss.setPlanner(planner)
    status = ss.solve(5.0)
    print(
        f"{status}: {planner.stats.expanded} nodes expanded, "
        f"{planner.stats.path_steps} moves, grid cost {planner.stats.grid_cost}"
    )
    if not ss.haveExactSolutionPath():
        return

    path = ss.getSolutionPath()
    print(f"grid path: {path.getStateCount()} states, {path.length():.2f} m")
    og.PathSimplifier(si).simplifyMax(path)
    print(f"simplified: {path.getStateCount()} states, {path.length():.2f} m")

    trajectory = time_parameterize(path, load_robot(), mode="smooth", si=si)
    limits = ", ".join(f"{name} {ratio:.2f}" for name, ratio in trajectory.check().items())
    print(f"trajectory: {trajectory.duration:.2f} s; peak / limit: {limits}")


# --8<-- [end:main]

if __name__ == "__main__":
    main()
