// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Tools > Boards (issue 16, point 7): the board registry (registry/board_registry.h) as a user
// reads it: the boards with their profile count, last date and verdict; a board's profiles
// with the bench, the verdict and the drift from the profile before; a profile file added
// under a board id. Only shows and forwards: the registry does the work.

#include <QDialog>
#include <memory>

class QLabel;
class QTableWidget;

namespace imuwb::registry {
class BoardRegistry;
}

namespace imuwb::views {

class BoardsWindow : public QDialog {
    Q_OBJECT
  public:
    // `location`: as --registry takes it; "" for the default (registry_location in QSettings,
    // else boards.sqlite in the application data folder).
    explicit BoardsWindow(const QString& location = {}, QWidget* parent = nullptr);
    ~BoardsWindow() override;
    // "" when opened, else why not (also shown in the window).
    const QString& error() const { return error_; }
    // Adds the profile file under `board_id`; "" or the reason it was refused.
    QString addProfile(const QString& path, const QString& board_id);
    void refresh();
    QTableWidget* boardsTable() const { return boards_; }
    QTableWidget* historyTable() const { return history_; }
    void showBoard(const QString& id);

  private:
    void chooseAndAdd();
    std::unique_ptr<registry::BoardRegistry> registry_;
    QString error_;
    QLabel* where_ = nullptr;
    QTableWidget *boards_ = nullptr, *history_ = nullptr;
};

}  // namespace imuwb::views
