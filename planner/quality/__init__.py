"""Quality: contact wrenches and friction cones (`wrench`), the grasp wrench space and
its ε and volume (`metrics`), and the task wrench space (`task_wrench`)."""
