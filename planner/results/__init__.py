"""Results: the ranked grasps as data and JSON (`result`, schema gddl-plan/1), the scene
as data (`scene`), the picture (`render`) and the Markdown report (`report`)."""
