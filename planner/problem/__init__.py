"""Problem building: the planning problem of one GraspSpecification, from the analysed
semantic model. `model` (the data), `geometry` (collision parts, mass, frames, regions),
`kinematics` (the hand's kinematic tree), `obstacles` (what a moving link may hit),
`build` (`build_problem`)."""
