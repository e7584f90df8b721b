// The studio's shell: a tab per page, chosen by the URL's hash (#/teach-mobile, ...), so that a
// reload keeps the page and the server needs no route of its own per page.
import { useEffect, useState } from "react";
import { TeachMobile } from "./pages/TeachMobile";
import { TeachManip } from "./pages/TeachManip";
import { ProgramPage } from "./pages/Program";
import { RunPage } from "./pages/Run";

const PAGES = [
  { id: "teach-mobile", title: "Teach (mobile robot)", Page: TeachMobile },
  { id: "teach-manipulator", title: "Teach (manipulator)", Page: TeachManip },
  { id: "program", title: "Program", Page: ProgramPage },
  { id: "run", title: "Run", Page: RunPage },
] as const;

function currentPage(): string {
  const id = window.location.hash.replace(/^#\/?/, "").split("?")[0];
  return PAGES.some((p) => p.id === id) ? id : PAGES[0].id;
}

export function App() {
  const [page, setPage] = useState(currentPage);
  useEffect(() => {
    const onHash = () => setPage(currentPage());
    window.addEventListener("hashchange", onHash);
    return () => window.removeEventListener("hashchange", onHash);
  }, []);
  const active = PAGES.find((p) => p.id === page) ?? PAGES[0];
  return (
    <div className="studio">
      <header className="studio-bar">
        <span className="studio-name">repertoire studio</span>
        <nav aria-label="pages">
          {PAGES.map((p) => (
            <a
              key={p.id}
              href={`#/${p.id}`}
              className={p.id === page ? "tab active" : "tab"}
              aria-current={p.id === page ? "page" : undefined}
            >
              {p.title}
            </a>
          ))}
        </nav>
      </header>
      <main className="studio-page" data-page={active.id}>
        <active.Page />
      </main>
    </div>
  );
}
