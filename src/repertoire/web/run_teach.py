"""(being written)"""

from __future__ import annotations

from fastapi import APIRouter

from repertoire.web.runs import RunSlot
from repertoire.web.workspace import Workspace


def router(workspace: Workspace, slot: RunSlot) -> APIRouter:
    """The page's endpoints."""
    return APIRouter()
