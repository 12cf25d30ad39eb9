# Which controller to submit to which RealAIGym stage: the table at the top of README.md
# and of the manual (docs/index.md) is generated from this file and the committed
# summaries it names. After changing either, regenerate the README's copy with
#     python docs/tools/stages.py --write
# tests/test_docs.py fails when the README's table differs from what this gives.
#
# A row:
#   stage, robot: the RealAIGym stage and robot
#   submit: what to hand in (Markdown)
#   ours: this project's figure, from a committed summary (CSV):
#     summary: the CSV file, relative to the repository root (its summary.md, when
#              present beside it, is what the figure links to)
#     row: the value of its `controller` column
#     format: a str.format string over that row's columns (numbers as floats)
#   pending: instead of `ours`, what is still to come (Markdown)
#   published: the best published figure:
#     table: simulation_v3 | robustness_v2 | simulation_v2: the best row of the tables in
#            vimppi_controller.leaderboard (paper.PAPER_RESULTS, robustness.PUBLISHED,
#            performance.PUBLISHED), which the summaries print beside our rows
#     or text + source: a figure that no table of the code holds, with its source
#
# To add the hardware twin's figures: give the hardware rows an `ours:` pointing at
# results/leaderboard_twin/<robot>/summary.csv (and drop `pending`), then --write.
stages:
  - stage: simulation_v3
    robot: pendubot
    submit: "`vimppi-smooth`: [`con_vimppi.py`](scripts/realaigym/leaderboard/pendubot/simulation_v3/con_vimppi.py) with `VIMPPI_CONFIG=pendubot_smooth`"
    ours:
      summary: results/leaderboard_paper/pendubot/summary.csv
      row: vimppi-smooth
      format: "{uptime_mean:.2f} +- {uptime_std:.2f} s uptime ({runs:.0f} runs, {samples:.0f} samples)"
    published: {table: simulation_v3}
  - stage: simulation_v3
    robot: acrobot
    submit: "`vimppi-smooth`: [`con_vimppi.py`](scripts/realaigym/leaderboard/acrobot/simulation_v3/con_vimppi.py) with `VIMPPI_CONFIG=acrobot_smooth`"
    ours:
      summary: results/leaderboard_paper/acrobot/summary.csv
      row: vimppi-smooth
      format: "{uptime_mean:.2f} +- {uptime_std:.2f} s uptime ({runs:.0f} runs, {samples:.0f} samples)"
    published: {table: simulation_v3}
  - stage: robustness_v2
    robot: pendubot
    submit: "`vimppi-robust`: [`con_vimppi_robust.py`](scripts/realaigym/leaderboard/pendubot/robustness_v2/con_vimppi_robust.py)"
    ours:
      summary: results/robustness_v2/pendubot/summary.csv
      row: vimppi-robust
      format: "{overall:.3f} overall (722 runs)"
    published: {table: robustness_v2}
  - stage: robustness_v2
    robot: acrobot
    submit: "`vimppi-robust`: [`con_vimppi_robust.py`](scripts/realaigym/leaderboard/acrobot/robustness_v2/con_vimppi_robust.py)"
    ours:
      summary: results/robustness_v2/acrobot/summary.csv
      row: vimppi-robust
      format: "{overall:.3f} overall (722 runs)"
    published: {table: robustness_v2}
  - stage: simulation_v2
    robot: pendubot
    submit: "`vimppi-efficient`: [`con_vimppi_efficient.py`](scripts/realaigym/leaderboard/pendubot/simulation_v2/con_vimppi_efficient.py)"
    ours:
      summary: results/simulation_v2/pendubot/summary.csv
      row: vimppi-efficient
      format: "{realai_score:.3f} RealAI score"
    published: {table: simulation_v2}
  - stage: simulation_v2
    robot: acrobot
    submit: "`vimppi-efficient`: [`con_vimppi_efficient.py`](scripts/realaigym/leaderboard/acrobot/simulation_v2/con_vimppi_efficient.py)"
    ours:
      summary: results/simulation_v2/acrobot/summary.csv
      row: vimppi-efficient
      format: "{realai_score:.3f} RealAI score"
    published: {table: simulation_v2}
  - stage: hardware (ICRA 2025)
    robot: pendubot
    submit: "[`con_vimppi_pendubot.py`](scripts/realaigym/real_hardware/con_vimppi_pendubot.py) (`configs/pendubot_twin.yaml`), run at SCHED_FIFO with one XLA thread, the passive joint driven within 0.5 N m, warm-started by the project's twin-trained AR-EAPO policy (issue 31)"
    ours:
      summary: results/leaderboard_twin/pendubot/summary.csv
      row: vimppi-twin
      format: "{uptime_mean:.2f} +- {uptime_std:.2f} s uptime on the twin ({runs:.0f} runs, the latency measured; AR-EAPO's hardware policy and the winner: results/leaderboard_twin)"
    published:
      text: "42.93 s uptime, acados NMPC (the winner), mean of 3 runs on the robot"
      source: "the organisers' records, real_ai_gym_leaderboard at commit 81ea5bc"
  - stage: hardware (ICRA 2025)
    robot: acrobot
    submit: "[`con_vimppi_acrobot.py`](scripts/realaigym/real_hardware/con_vimppi_acrobot.py) (`configs/acrobot_twin.yaml`), run at SCHED_FIFO with one XLA thread, the passive joint driven within 0.5 N m (issue 31)"
    ours:
      summary: results/leaderboard_twin/acrobot/summary.csv
      row: vimppi-twin
      format: "{uptime_mean:.2f} +- {uptime_std:.2f} s uptime on the twin ({runs:.0f} runs, the latency measured; AR-EAPO's hardware policy and the winner: results/leaderboard_twin)"
    published:
      text: "45.28 s uptime, acados NMPC (the winner), mean of 3 runs on the robot"
      source: "the organisers' records, real_ai_gym_leaderboard at commit 81ea5bc"
