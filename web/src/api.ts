// The studio's calls to its server: JSON over HTTP, with the server's one-line reason on error,
// and WebSockets on the same host.

export class ApiError extends Error {
  constructor(
    public status: number,
    message: string,
  ) {
    super(message);
  }
}

async function answer<T>(response: Response): Promise<T> {
  if (!response.ok) {
    let detail = response.statusText;
    try {
      const body = await response.json();
      detail = typeof body.detail === "string" ? body.detail : JSON.stringify(body.detail);
    } catch {
      /* not JSON: keep the status text */
    }
    throw new ApiError(response.status, detail);
  }
  return (await response.json()) as T;
}

export async function getJson<T>(path: string): Promise<T> {
  return answer<T>(await fetch(path));
}

export async function postJson<T>(path: string, body: unknown = {}): Promise<T> {
  return answer<T>(
    await fetch(path, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body),
    }),
  );
}

/** A workspace file's text (GET /api/files/NAME). */
export async function readFile(name: string): Promise<string> {
  const response = await fetch(`/api/files/${encodeURI(name)}`);
  if (!response.ok) throw new ApiError(response.status, (await response.json()).detail);
  return response.text();
}

/** Write a workspace file (PUT /api/files/NAME). */
export async function writeFile(name: string, data: string | Blob): Promise<void> {
  await answer(await fetch(`/api/files/${encodeURI(name)}`, { method: "PUT", body: data }));
}

/** The workspace's files, relative to it. */
export async function listFiles(): Promise<string[]> {
  return (await getJson<{ files: string[] }>("/api/files")).files;
}

/** A WebSocket to the studio's server at PATH ("/ws/..."). */
export function socket(path: string): WebSocket {
  const scheme = window.location.protocol === "https:" ? "wss" : "ws";
  return new WebSocket(`${scheme}://${window.location.host}${path}`);
}
