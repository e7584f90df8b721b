"""(being written)"""

from __future__ import annotations

from fastapi import APIRouter

from repertoire.web.workspace import Workspace


def router(workspace: Workspace) -> APIRouter:
    """The page's endpoints."""
    return APIRouter()
