// Placeholder: terminal progress bar (owned by the renderer issue).
#pragma once
