"""Test doubles for the orchestration tests only: solve functions that answer, fail, die or
hang on purpose. The real planners are exercised in test_real_campaign.py."""

from __future__ import annotations

import os
import time


def echo(task):
    """Answers its task, doubled."""
    return task * 2


def raising(task):
    if task == 3:
        raise RuntimeError("the planner's wrapper broke on task 3")
    return task * 2


def dying(task):
    if task == 3:
        os._exit(9)  # the worker process dies without a word
    time.sleep(0.05)
    return task * 2


def sleeping(task):
    time.sleep(task)
    return task
